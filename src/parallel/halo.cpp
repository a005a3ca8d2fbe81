// Halo plan: construction from the replicated graph and partition, exchanges.
#include "parallel/halo.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

namespace tubebed::parallel {

namespace {

constexpr int halo_tag = 7101;
constexpr int halo_sum_tag = 7102;
constexpr int halo_verify_tag = 7103;

int byteCount(std::size_t bytes) {
    if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw Fault("halo exchange: message of " + std::to_string(bytes) +
                    " bytes exceeds MPI's int count");
    return static_cast<int>(bytes);
}

// Cells within graph distance `depth` of the seeds (seeds included), in visiting order.
// `stamp` is a per-cell scratch array; cells marked with `mark` count as visited.
void boundedBfs(const CsrGraph& graph, std::span<const std::int64_t> seeds, int depth,
                std::vector<int>& stamp, int mark, std::vector<std::int64_t>& visited) {
    visited.clear();
    for (std::int64_t s : seeds) {
        if (stamp[static_cast<std::size_t>(s)] == mark)
            continue;
        stamp[static_cast<std::size_t>(s)] = mark;
        visited.push_back(s);
    }
    std::size_t level_begin = 0;
    for (int level = 0; level < depth; ++level) {
        const std::size_t level_end = visited.size();
        for (std::size_t v = level_begin; v < level_end; ++v) {
            for (std::int64_t d : graph.neighbours(visited[v])) {
                if (stamp[static_cast<std::size_t>(d)] == mark)
                    continue;
                stamp[static_cast<std::size_t>(d)] = mark;
                visited.push_back(d);
            }
        }
        level_begin = level_end;
    }
}

} // namespace

HaloPlan HaloPlan::build(const Communicator& comm, const CsrGraph& graph,
                         const Partition& partition, int depth) {
    if (partition.num_parts != comm.size())
        throw InternalError("halo plan: partition has " + std::to_string(partition.num_parts) +
                            " parts for " + std::to_string(comm.size()) + " ranks");
    if (partition.numCells() != graph.numVertices())
        throw InternalError("halo plan: partition and graph differ in cell count");
    if (depth < 0)
        throw InternalError("halo plan: negative depth");
    const int me = comm.rank();
    const auto num_cells = static_cast<std::size_t>(graph.numVertices());

    HaloPlan plan;
    plan.comm_ = comm;
    plan.depth_ = depth;
    std::vector<std::int64_t> owned = partition.cellsOf(me);
    plan.num_owned_ = static_cast<LocalIndex>(owned.size());

    // Halo: the depth-neighbourhood of the owned cells, minus the owned cells.
    std::vector<int> stamp(num_cells, -1);
    std::vector<std::int64_t> reached;
    boundedBfs(graph, owned, depth, stamp, 0, reached);
    std::vector<std::int64_t> halo;
    for (std::int64_t c : reached)
        if (partition.owner[static_cast<std::size_t>(c)] != me)
            halo.push_back(c);
    std::sort(halo.begin(), halo.end(), [&](std::int64_t a, std::int64_t b) {
        const int oa = partition.owner[static_cast<std::size_t>(a)];
        const int ob = partition.owner[static_cast<std::size_t>(b)];
        return oa != ob ? oa < ob : a < b;
    });

    plan.local_to_global_ = owned;
    plan.local_to_global_.insert(plan.local_to_global_.end(), halo.begin(), halo.end());
    plan.global_to_local_.assign(num_cells, -1);
    for (std::size_t l = 0; l < plan.local_to_global_.size(); ++l)
        plan.global_to_local_[static_cast<std::size_t>(plan.local_to_global_[l])] =
            static_cast<LocalIndex>(l);

    // Sends to q: my owned cells within `depth` of a cell of q. Such a cell of q is in my
    // halo, so a bounded search from each halo cell finds them all.
    std::vector<std::vector<std::int64_t>> send_to(static_cast<std::size_t>(comm.size()));
    std::vector<int> sent_to(num_cells, -1); // last rank a cell was listed for
    std::fill(stamp.begin(), stamp.end(), -1);
    int search = 0;
    for (std::int64_t h : halo) {
        const int q = partition.owner[static_cast<std::size_t>(h)];
        const std::int64_t seed[] = {h};
        boundedBfs(graph, seed, depth, stamp, search++, reached);
        for (std::int64_t c : reached) {
            if (partition.owner[static_cast<std::size_t>(c)] != me ||
                sent_to[static_cast<std::size_t>(c)] == q)
                continue;
            // Halo cells are sorted by owner, so a cell listed for q is only ever seen again
            // while q's cells are being searched.
            sent_to[static_cast<std::size_t>(c)] = q;
            send_to[static_cast<std::size_t>(q)].push_back(c);
        }
    }

    std::size_t halo_position = static_cast<std::size_t>(plan.num_owned_);
    for (int q = 0; q < comm.size(); ++q) {
        auto& cells = send_to[static_cast<std::size_t>(q)];
        std::size_t recv_count = 0;
        while (halo_position + recv_count < plan.local_to_global_.size() &&
               partition.owner[static_cast<std::size_t>(
                   plan.local_to_global_[halo_position + recv_count])] == q)
            ++recv_count;
        if (cells.empty() && recv_count == 0)
            continue;
        std::sort(cells.begin(), cells.end());
        Neighbour neighbour;
        neighbour.rank = q;
        neighbour.send.reserve(cells.size());
        for (std::int64_t c : cells)
            neighbour.send.push_back(plan.global_to_local_[static_cast<std::size_t>(c)]);
        neighbour.recv_first = static_cast<LocalIndex>(halo_position);
        neighbour.recv_count = static_cast<LocalIndex>(recv_count);
        halo_position += recv_count;
        plan.total_send_ += neighbour.send.size();
        plan.neighbours_.push_back(std::move(neighbour));
    }
    TUBEBED_ASSERT(halo_position == plan.local_to_global_.size());

    // Room for three doubles per cell (vector fields) in both directions.
    plan.reserveBuffer(
        3 * sizeof(double) *
        std::max<std::size_t>(plan.total_send_, static_cast<std::size_t>(plan.numHalo())));
    plan.requests_.resize(2 * plan.neighbours_.size());
#ifndef NDEBUG
    plan.verify();
#endif
    return plan;
}

LocalIndex HaloPlan::localOf(std::int64_t global) const {
    if (global < 0 || static_cast<std::size_t>(global) >= global_to_local_.size())
        return -1;
    return global_to_local_[static_cast<std::size_t>(global)];
}

void HaloPlan::verify() const {
    const int size = comm_.size();
    std::vector<int> send_counts(static_cast<std::size_t>(size), 0);
    std::vector<int> expected_recv(static_cast<std::size_t>(size), 0);
    for (const Neighbour& n : neighbours_) {
        send_counts[static_cast<std::size_t>(n.rank)] = static_cast<int>(n.send.size());
        expected_recv[static_cast<std::size_t>(n.rank)] = n.recv_count;
    }
    std::vector<int> recv_counts(static_cast<std::size_t>(size), 0);
    checkMpi(
        MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_.raw()),
        "MPI_Alltoall");
    int mismatch = recv_counts != expected_recv ? 1 : 0;

    std::vector<std::vector<std::int64_t>> outgoing(neighbours_.size());
    std::vector<std::vector<std::int64_t>> incoming(neighbours_.size());
    std::vector<MPI_Request> requests;
    for (std::size_t i = 0; i < neighbours_.size(); ++i) {
        const Neighbour& n = neighbours_[i];
        incoming[i].resize(static_cast<std::size_t>(recv_counts[static_cast<std::size_t>(n.rank)]));
        for (LocalIndex l : n.send)
            outgoing[i].push_back(globalOf(l));
        requests.emplace_back();
        checkMpi(MPI_Irecv(incoming[i].data(), static_cast<int>(incoming[i].size()), MPI_INT64_T,
                           n.rank, halo_verify_tag, comm_.raw(), &requests.back()),
                 "MPI_Irecv");
        requests.emplace_back();
        checkMpi(MPI_Isend(outgoing[i].data(), static_cast<int>(outgoing[i].size()), MPI_INT64_T,
                           n.rank, halo_verify_tag, comm_.raw(), &requests.back()),
                 "MPI_Isend");
    }
    checkMpi(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE),
             "MPI_Waitall");
    for (std::size_t i = 0; i < neighbours_.size() && !mismatch; ++i) {
        const Neighbour& n = neighbours_[i];
        if (incoming[i].size() != static_cast<std::size_t>(n.recv_count)) {
            mismatch = 1;
            break;
        }
        for (LocalIndex k = 0; k < n.recv_count; ++k)
            if (incoming[i][static_cast<std::size_t>(k)] != globalOf(n.recv_first + k))
                mismatch = 1;
    }
    if (comm_.max(mismatch) != 0)
        throw InternalError("halo plan: send and receive lists disagree between ranks");
}

void HaloPlan::checkSize(std::size_t size, int components) const {
    if (components < 1 ||
        size != static_cast<std::size_t>(numLocal()) * static_cast<std::size_t>(components))
        throw InternalError("halo exchange: field has " + std::to_string(size) +
                            " values, expected " + std::to_string(numLocal()) + " cells x " +
                            std::to_string(components));
}

void HaloPlan::reserveBuffer(std::size_t bytes) const {
    if (buffer_.size() < bytes)
        buffer_.resize(bytes);
}

void HaloPlan::exchangeBytes(std::byte* values, std::size_t bytes_per_cell) const {
    reserveBuffer(total_send_ * bytes_per_cell);
    std::size_t offset = 0;
    std::size_t request = 0;
    for (const Neighbour& n : neighbours_) {
        checkMpi(MPI_Irecv(values + static_cast<std::size_t>(n.recv_first) * bytes_per_cell,
                           byteCount(static_cast<std::size_t>(n.recv_count) * bytes_per_cell),
                           MPI_BYTE, n.rank, halo_tag, comm_.raw(), &requests_[request++]),
                 "MPI_Irecv");
        std::byte* block = buffer_.data() + offset;
        for (std::size_t k = 0; k < n.send.size(); ++k)
            std::memcpy(block + k * bytes_per_cell,
                        values + static_cast<std::size_t>(n.send[k]) * bytes_per_cell,
                        bytes_per_cell);
        checkMpi(MPI_Isend(block, byteCount(n.send.size() * bytes_per_cell), MPI_BYTE, n.rank,
                           halo_tag, comm_.raw(), &requests_[request++]),
                 "MPI_Isend");
        offset += n.send.size() * bytes_per_cell;
    }
    checkMpi(MPI_Waitall(static_cast<int>(request), requests_.data(), MPI_STATUSES_IGNORE),
             "MPI_Waitall");
}

template <typename T>
void HaloPlan::sumToOwnersImpl(T* values, int components) const {
    const auto width = static_cast<std::size_t>(components);
    const std::size_t bytes_per_cell = sizeof(T) * width;
    reserveBuffer(total_send_ * bytes_per_cell);
    std::size_t offset = 0;
    std::size_t request = 0;
    for (const Neighbour& n : neighbours_) {
        checkMpi(MPI_Irecv(buffer_.data() + offset, byteCount(n.send.size() * bytes_per_cell),
                           MPI_BYTE, n.rank, halo_sum_tag, comm_.raw(), &requests_[request++]),
                 "MPI_Irecv");
        checkMpi(MPI_Isend(values + static_cast<std::size_t>(n.recv_first) * width,
                           byteCount(static_cast<std::size_t>(n.recv_count) * bytes_per_cell),
                           MPI_BYTE, n.rank, halo_sum_tag, comm_.raw(), &requests_[request++]),
                 "MPI_Isend");
        offset += n.send.size() * bytes_per_cell;
    }
    checkMpi(MPI_Waitall(static_cast<int>(request), requests_.data(), MPI_STATUSES_IGNORE),
             "MPI_Waitall");
    // Add in neighbour-rank order, so that the result does not depend on arrival order.
    offset = 0;
    for (const Neighbour& n : neighbours_) {
        for (std::size_t k = 0; k < n.send.size(); ++k) {
            T* target = values + static_cast<std::size_t>(n.send[k]) * width;
            for (std::size_t c = 0; c < width; ++c) {
                T contribution;
                std::memcpy(&contribution, buffer_.data() + offset, sizeof(T));
                target[c] += contribution;
                offset += sizeof(T);
            }
        }
    }
    std::fill(values + static_cast<std::size_t>(num_owned_) * width,
              values + static_cast<std::size_t>(numLocal()) * width, T{0});
}

void HaloPlan::sumToOwners(std::span<double> values, int components) const {
    checkSize(values.size(), components);
    sumToOwnersImpl(values.data(), components);
}

void HaloPlan::sumToOwners(std::span<std::int64_t> values, int components) const {
    checkSize(values.size(), components);
    sumToOwnersImpl(values.data(), components);
}

void HaloPlan::sumToOwners(std::span<Vec3> values) const {
    checkSize(values.size(), 1);
    static_assert(sizeof(Vec3) == 3 * sizeof(double));
    sumToOwnersImpl(values.empty() ? nullptr : values.data()->data(), 3);
}

} // namespace tubebed::parallel
