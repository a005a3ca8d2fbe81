// Ghost regions (which ranks are near a point) and the ghost plan (build, gather, scatter-add).
#include "parallel/ghosts.hpp"

#include "core/error.hpp"
#include "parallel/pack.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace tubebed::parallel {

using particles::ParticleStore;

namespace {

constexpr int ghost_count_tag = 7201;
constexpr int ghost_build_tag = 7202;
constexpr int ghost_gather_tag = 7203;
constexpr int ghost_scatter_tag = 7204;

Real boxGap(const CellBox& a, const CellBox& b) {
    Vec3 gap;
    for (int k = 0; k < 3; ++k)
        gap[k] = std::max({Real{0}, b.lo[k] - a.hi[k], a.lo[k] - b.hi[k]});
    return gap.norm();
}

int byteCount(std::size_t bytes) {
    if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw Fault("ghost exchange: message of " + std::to_string(bytes) +
                    " bytes exceeds MPI's int count");
    return static_cast<int>(bytes);
}

} // namespace

Real distanceToBox(const Vec3& point, const CellBox& box) {
    Vec3 gap;
    for (int k = 0; k < 3; ++k)
        gap[k] = std::max({Real{0}, box.lo[k] - point[k], point[k] - box.hi[k]});
    return gap.norm();
}

namespace detail {

void BoxBins::build(std::span<const CellBox> boxes, Real grown_by) {
    dims = {0, 0, 0};
    start.assign(1, 0);
    items.clear();
    if (boxes.empty())
        return;
    lo = Vec3::Constant(std::numeric_limits<Real>::max());
    hi = Vec3::Constant(std::numeric_limits<Real>::lowest());
    Real extent_sum = 0;
    for (const CellBox& b : boxes) {
        lo = lo.cwiseMin(b.lo - Vec3::Constant(grown_by));
        hi = hi.cwiseMax(b.hi + Vec3::Constant(grown_by));
        extent_sum += (b.hi - b.lo).maxCoeff();
    }
    // Bins about one cell (or one ghost distance) wide; coarser if that makes too many bins.
    bin_size = std::max(extent_sum / static_cast<Real>(boxes.size()), grown_by);
    const Vec3 span = hi - lo;
    if (!(bin_size > 0))
        bin_size = std::max(span.maxCoeff(), Real{1e-12});
    const double max_bins = 4.0 * static_cast<double>(boxes.size()) + 64.0;
    for (;;) {
        double total = 1;
        for (int k = 0; k < 3; ++k) {
            dims[static_cast<std::size_t>(k)] =
                std::max(1, static_cast<int>(std::ceil(span[k] / bin_size)));
            total *= dims[static_cast<std::size_t>(k)];
        }
        if (total <= max_bins)
            break;
        bin_size *= 1.25;
    }
    auto binRange = [&](const CellBox& b, std::array<int, 3>& first, std::array<int, 3>& last) {
        for (std::size_t k = 0; k < 3; ++k) {
            const auto axis = static_cast<Eigen::Index>(k);
            const int d = dims[k];
            first[k] = std::clamp(
                static_cast<int>(std::floor((b.lo[axis] - grown_by - lo[axis]) / bin_size)), 0,
                d - 1);
            last[k] = std::clamp(
                static_cast<int>(std::floor((b.hi[axis] + grown_by - lo[axis]) / bin_size)), 0,
                d - 1);
        }
    };
    const std::size_t num_bins = static_cast<std::size_t>(dims[0]) *
                                 static_cast<std::size_t>(dims[1]) *
                                 static_cast<std::size_t>(dims[2]);
    std::vector<std::size_t> count(num_bins + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
        for (std::size_t i = 0; i < boxes.size(); ++i) {
            std::array<int, 3> first{}, last{};
            binRange(boxes[i], first, last);
            for (int z = first[2]; z <= last[2]; ++z)
                for (int y = first[1]; y <= last[1]; ++y)
                    for (int x = first[0]; x <= last[0]; ++x) {
                        const std::size_t bin =
                            (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims[1]) +
                             static_cast<std::size_t>(y)) *
                                static_cast<std::size_t>(dims[0]) +
                            static_cast<std::size_t>(x);
                        if (pass == 0)
                            ++count[bin + 1];
                        else
                            items[count[bin]++] = static_cast<std::int32_t>(i);
                    }
        }
        if (pass == 0) {
            for (std::size_t b = 0; b < num_bins; ++b)
                count[b + 1] += count[b];
            start = count;
            items.resize(count[num_bins]);
        }
    }
}

std::span<const std::int32_t> BoxBins::near(const Vec3& point) const {
    if (items.empty())
        return {};
    std::array<int, 3> index{};
    for (std::size_t k = 0; k < 3; ++k) {
        const auto axis = static_cast<Eigen::Index>(k);
        if (!(point[axis] >= lo[axis] && point[axis] <= hi[axis]))
            return {};
        index[k] = std::min(dims[k] - 1,
                            static_cast<int>(std::floor((point[axis] - lo[axis]) / bin_size)));
    }
    const std::size_t bin =
        (static_cast<std::size_t>(index[2]) * static_cast<std::size_t>(dims[1]) +
         static_cast<std::size_t>(index[1])) *
            static_cast<std::size_t>(dims[0]) +
        static_cast<std::size_t>(index[0]);
    return {items.data() + start[bin], items.data() + start[bin + 1]};
}

template <typename Visit>
bool BoxBins::anyOverlapping(const CellBox& box, Visit&& visit) const {
    if (items.empty())
        return false;
    std::array<int, 3> first{}, last{};
    for (std::size_t k = 0; k < 3; ++k) {
        const auto axis = static_cast<Eigen::Index>(k);
        if (box.hi[axis] < lo[axis] || box.lo[axis] > hi[axis])
            return false;
        first[k] = std::clamp(static_cast<int>(std::floor((box.lo[axis] - lo[axis]) / bin_size)), 0,
                              dims[k] - 1);
        last[k] = std::clamp(static_cast<int>(std::floor((box.hi[axis] - lo[axis]) / bin_size)), 0,
                             dims[k] - 1);
    }
    for (int z = first[2]; z <= last[2]; ++z)
        for (int y = first[1]; y <= last[1]; ++y)
            for (int x = first[0]; x <= last[0]; ++x) {
                const std::size_t bin =
                    (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims[1]) +
                     static_cast<std::size_t>(y)) *
                        static_cast<std::size_t>(dims[0]) +
                    static_cast<std::size_t>(x);
                for (std::size_t i = start[bin]; i < start[bin + 1]; ++i)
                    if (visit(items[i]))
                        return true;
            }
    return false;
}

} // namespace detail

GhostRegions::GhostRegions(const Communicator& comm, const Partition& partition,
                           std::span<const CellBox> cell_boxes, Real max_distance)
    : me_(comm.rank()), max_distance_(max_distance) {
    if (static_cast<std::int64_t>(cell_boxes.size()) != partition.numCells())
        throw InternalError("ghost regions: one box per cell expected");
    if (partition.num_parts != comm.size())
        throw InternalError("ghost regions: partition does not match the communicator");
    if (!(max_distance >= 0))
        throw InternalError("ghost regions: negative ghost distance");
    // Neighbourship is symmetric only if every rank uses the same distance.
    if (comm.min(max_distance) != comm.max(max_distance))
        throw InternalError("ghost regions: ranks disagree on the ghost distance");

    std::vector<CellBox> mine;
    for (std::size_t c = 0; c < cell_boxes.size(); ++c)
        if (partition.owner[c] == me_)
            mine.push_back(cell_boxes[c]);
    detail::BoxBins my_bins;
    my_bins.build(mine, max_distance);

    // Other ranks' cells within max_distance of one of ours, grouped by rank.
    std::vector<std::size_t> candidates;
    for (std::size_t c = 0; c < cell_boxes.size(); ++c) {
        if (partition.owner[c] == me_)
            continue;
        const CellBox& other = cell_boxes[c];
        const bool near = my_bins.anyOverlapping(other, [&](std::int32_t m) {
            return boxGap(mine[static_cast<std::size_t>(m)], other) <= max_distance;
        });
        if (near)
            candidates.push_back(c);
    }
    std::stable_sort(candidates.begin(), candidates.end(), [&](std::size_t a, std::size_t b) {
        return partition.owner[a] < partition.owner[b];
    });
    for (std::size_t c : candidates) {
        boxes_.push_back(cell_boxes[c]);
        box_rank_.push_back(partition.owner[c]);
        if (neighbour_ranks_.empty() || neighbour_ranks_.back() != partition.owner[c])
            neighbour_ranks_.push_back(partition.owner[c]);
    }
    bins_.build(boxes_, max_distance);
}

void GhostRegions::ranksNear(const Vec3& point, Real distance, std::vector<int>& ranks) const {
    TUBEBED_ASSERT(distance <= max_distance_);
    ranks.clear();
    // Items are ascending, so grouped by rank: once a rank is found, skip its other cells.
    for (std::int32_t item : bins_.near(point)) {
        const int rank = box_rank_[static_cast<std::size_t>(item)];
        if (!ranks.empty() && ranks.back() == rank)
            continue;
        if (distanceToBox(point, boxes_[static_cast<std::size_t>(item)]) <= distance)
            ranks.push_back(rank);
    }
}

GhostPlan GhostPlan::build(const Communicator& comm, ParticleStore& store,
                           const Partition& partition, std::span<const CellBox> cell_boxes,
                           Real distance) {
    const GhostRegions regions(comm, partition, cell_boxes, distance);
    return build(comm, store, regions, distance);
}

GhostPlan GhostPlan::build(const Communicator& comm, ParticleStore& store,
                           const GhostRegions& regions, Real distance) {
    if (distance > regions.maxDistance())
        throw InternalError("ghost plan: distance " + std::to_string(distance) +
                            " exceeds the regions' maximum " +
                            std::to_string(regions.maxDistance()));
    store.clearGhosts();
    GhostPlan plan;
    plan.comm_ = comm;
    plan.num_owned_ = store.numOwned();

    std::vector<int> slot_of_rank(static_cast<std::size_t>(comm.size()), -1);
    for (int q : regions.neighbourRanks()) {
        slot_of_rank[static_cast<std::size_t>(q)] = static_cast<int>(plan.neighbours_.size());
        plan.neighbours_.push_back(Neighbour{q, {}, 0, 0});
    }
    std::vector<int> near;
    for (std::size_t i = 0; i < plan.num_owned_; ++i) {
        regions.ranksNear(store.position[i], distance, near);
        for (int q : near)
            plan.neighbours_[static_cast<std::size_t>(slot_of_rank[static_cast<std::size_t>(q)])]
                .send.push_back(static_cast<LocalIndex>(i));
    }

    const std::size_t n = plan.neighbours_.size();
    plan.requests_.resize(2 * n);
    std::vector<std::int64_t> send_counts(n), recv_counts(n);
    for (std::size_t k = 0; k < n; ++k) {
        send_counts[k] = static_cast<std::int64_t>(plan.neighbours_[k].send.size());
        checkMpi(MPI_Irecv(&recv_counts[k], 1, MPI_INT64_T, plan.neighbours_[k].rank,
                           ghost_count_tag, comm.raw(), &plan.requests_[2 * k]),
                 "MPI_Irecv");
        checkMpi(MPI_Isend(&send_counts[k], 1, MPI_INT64_T, plan.neighbours_[k].rank,
                           ghost_count_tag, comm.raw(), &plan.requests_[2 * k + 1]),
                 "MPI_Isend");
    }
    checkMpi(MPI_Waitall(static_cast<int>(2 * n), plan.requests_.data(), MPI_STATUSES_IGNORE),
             "MPI_Waitall");
    for (std::size_t k = 0; k < n; ++k) {
        plan.neighbours_[k].recv_first = plan.total_recv_;
        plan.neighbours_[k].recv_count = static_cast<std::size_t>(recv_counts[k]);
        plan.total_recv_ += plan.neighbours_[k].recv_count;
        plan.total_send_ += plan.neighbours_[k].send.size();
    }

    // One pair of buffers, sized for the largest of the three exchanges.
    const std::size_t build_record = particles::bytesPerParticle(particles::ghost_columns);
    const std::size_t gather_record = particles::bytesPerParticle(particles::ghost_refresh_columns);
    const std::size_t scatter_record =
        particles::bytesPerParticle(particles::ghost_reverse_columns);
    plan.send_buffer_.resize(
        std::max({plan.total_send_ * build_record, plan.total_send_ * gather_record,
                  plan.total_recv_ * scatter_record}));
    plan.recv_buffer_.resize(
        std::max({plan.total_recv_ * build_record, plan.total_recv_ * gather_record,
                  plan.total_send_ * scatter_record}));

    std::size_t send_offset = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const Neighbour& nb = plan.neighbours_[k];
        checkMpi(MPI_Irecv(plan.recv_buffer_.data() + nb.recv_first * build_record,
                           byteCount(nb.recv_count * build_record), MPI_BYTE, nb.rank,
                           ghost_build_tag, comm.raw(), &plan.requests_[2 * k]),
                 "MPI_Irecv");
        const std::size_t bytes = detail::packColumns(store, particles::ghost_columns, nb.send,
                                                      plan.send_buffer_.data() + send_offset);
        checkMpi(MPI_Isend(plan.send_buffer_.data() + send_offset, byteCount(bytes), MPI_BYTE,
                           nb.rank, ghost_build_tag, comm.raw(), &plan.requests_[2 * k + 1]),
                 "MPI_Isend");
        send_offset += bytes;
    }
    checkMpi(MPI_Waitall(static_cast<int>(2 * n), plan.requests_.data(), MPI_STATUSES_IGNORE),
             "MPI_Waitall");
    store.resizeGhosts(plan.total_recv_);
    for (const Neighbour& nb : plan.neighbours_)
        detail::unpackColumns(store, particles::ghost_columns, plan.num_owned_ + nb.recv_first,
                              nb.recv_count,
                              plan.recv_buffer_.data() + nb.recv_first * build_record);
    return plan;
}

void GhostPlan::checkStore(const ParticleStore& store) const {
    if (store.numOwned() != num_owned_ || store.numGhosts() != total_recv_)
        throw InternalError("ghost plan used on a store that changed since the plan was built (" +
                            std::to_string(store.numOwned()) + " owned, " +
                            std::to_string(store.numGhosts()) + " ghosts; plan has " +
                            std::to_string(num_owned_) + " and " + std::to_string(total_recv_) +
                            ")");
}

void GhostPlan::gather(ParticleStore& store) {
    startGather(store);
    finishGather(store);
}

void GhostPlan::startGather(ParticleStore& store) {
    checkStore(store);
    if (gather_started_)
        throw InternalError("GhostPlan::startGather: the last gather was not finished");
    const std::size_t record = particles::bytesPerParticle(particles::ghost_refresh_columns);
    std::size_t send_offset = 0;
    const std::size_t n = neighbours_.size();
    for (std::size_t k = 0; k < n; ++k) {
        const Neighbour& nb = neighbours_[k];
        checkMpi(MPI_Irecv(recv_buffer_.data() + nb.recv_first * record,
                           byteCount(nb.recv_count * record), MPI_BYTE, nb.rank, ghost_gather_tag,
                           comm_.raw(), &requests_[2 * k]),
                 "MPI_Irecv");
        const std::size_t bytes = detail::packColumns(store, particles::ghost_refresh_columns,
                                                      nb.send, send_buffer_.data() + send_offset);
        checkMpi(MPI_Isend(send_buffer_.data() + send_offset, byteCount(bytes), MPI_BYTE, nb.rank,
                           ghost_gather_tag, comm_.raw(), &requests_[2 * k + 1]),
                 "MPI_Isend");
        send_offset += bytes;
    }
    gather_started_ = true;
}

void GhostPlan::finishGather(ParticleStore& store) {
    checkStore(store);
    if (!gather_started_)
        throw InternalError("GhostPlan::finishGather: no gather was started");
    gather_started_ = false;
    const std::size_t record = particles::bytesPerParticle(particles::ghost_refresh_columns);
    checkMpi(MPI_Waitall(static_cast<int>(2 * neighbours_.size()), requests_.data(),
                         MPI_STATUSES_IGNORE),
             "MPI_Waitall");
    for (const Neighbour& nb : neighbours_)
        detail::unpackColumns(store, particles::ghost_refresh_columns, num_owned_ + nb.recv_first,
                              nb.recv_count, recv_buffer_.data() + nb.recv_first * record);
}

void GhostPlan::scatterAdd(ParticleStore& store) {
    checkStore(store);
    if (gather_started_)
        throw InternalError("GhostPlan::scatterAdd: a gather is under way");
    static_assert(particles::ghost_reverse_columns.size() == 2 &&
                  particles::ghost_reverse_columns[0] == particles::Column::force &&
                  particles::ghost_reverse_columns[1] == particles::Column::torque);
    const std::size_t record = particles::bytesPerParticle(particles::ghost_reverse_columns);
    const std::size_t n = neighbours_.size();
    std::size_t recv_offset = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const Neighbour& nb = neighbours_[k];
        checkMpi(MPI_Irecv(recv_buffer_.data() + recv_offset, byteCount(nb.send.size() * record),
                           MPI_BYTE, nb.rank, ghost_scatter_tag, comm_.raw(), &requests_[2 * k]),
                 "MPI_Irecv");
        recv_offset += nb.send.size() * record;
        // The ghosts from this neighbour are one contiguous block of the store.
        std::byte* block = send_buffer_.data() + nb.recv_first * record;
        std::byte* cursor = block;
        for (particles::Column column : particles::ghost_reverse_columns) {
            const auto bytes = store.columnBytes(column);
            const std::size_t length = nb.recv_count * bytes.bytes_per_particle;
            if (length > 0)
                std::memcpy(cursor,
                            bytes.data + (num_owned_ + nb.recv_first) * bytes.bytes_per_particle,
                            length);
            cursor += length;
        }
        checkMpi(MPI_Isend(block, byteCount(nb.recv_count * record), MPI_BYTE, nb.rank,
                           ghost_scatter_tag, comm_.raw(), &requests_[2 * k + 1]),
                 "MPI_Isend");
    }
    checkMpi(MPI_Waitall(static_cast<int>(2 * n), requests_.data(), MPI_STATUSES_IGNORE),
             "MPI_Waitall");
    // Sum in neighbour-rank order: the result does not depend on message arrival order.
    recv_offset = 0;
    for (const Neighbour& nb : neighbours_) {
        const std::size_t count = nb.send.size();
        const std::byte* forces = recv_buffer_.data() + recv_offset;
        const std::byte* torques = forces + count * sizeof(Vec3);
        for (std::size_t k = 0; k < count; ++k) {
            Real f[3];
            Real t[3];
            std::memcpy(f, forces + k * sizeof(Vec3), sizeof f);
            std::memcpy(t, torques + k * sizeof(Vec3), sizeof t);
            const auto owner = static_cast<std::size_t>(nb.send[k]);
            store.force[owner] += Vec3(f[0], f[1], f[2]);
            store.torque[owner] += Vec3(t[0], t[1], t[2]);
        }
        recv_offset += count * record;
    }
    for (std::size_t g = num_owned_; g < store.size(); ++g) {
        store.force[g].setZero();
        store.torque[g].setZero();
    }
}

} // namespace tubebed::parallel
