// Particle migration by destination rank.
#include "parallel/migration.hpp"

#include "core/error.hpp"
#include "parallel/pack.hpp"

#include <limits>
#include <string>
#include <vector>

namespace tubebed::parallel {

MigrationCounts migrate(const Communicator& comm, particles::ParticleStore& store,
                        std::span<const int> destination) {
    using particles::migrating_columns;
    store.clearGhosts();
    const std::size_t n_owned = store.numOwned();
    if (destination.size() != n_owned)
        throw InternalError("migrate: " + std::to_string(destination.size()) +
                            " destinations for " + std::to_string(n_owned) + " particles");
    const int me = comm.rank();
    const auto size = static_cast<std::size_t>(comm.size());

    MigrationCounts counts;
    std::vector<std::vector<LocalIndex>> leaving(size);
    std::vector<std::uint8_t> keep(n_owned, 1);
    for (std::size_t i = 0; i < n_owned; ++i) {
        const int d = destination[i];
        if (d < -1 || d >= comm.size())
            throw InternalError("migrate: destination rank " + std::to_string(d) + " out of range");
        if (d == me)
            continue;
        keep[i] = 0;
        if (d < 0) {
            ++counts.deleted;
            continue;
        }
        leaving[static_cast<std::size_t>(d)].push_back(static_cast<LocalIndex>(i));
        ++counts.sent;
    }

    std::vector<int> send_particles(size, 0);
    for (std::size_t r = 0; r < size; ++r)
        send_particles[r] = static_cast<int>(leaving[r].size());
    std::vector<int> recv_particles(size, 0);
    checkMpi(MPI_Alltoall(send_particles.data(), 1, MPI_INT, recv_particles.data(), 1, MPI_INT,
                          comm.raw()),
             "MPI_Alltoall");

    const std::size_t record = particles::bytesPerParticle(migrating_columns);
    auto toCount = [](std::size_t bytes) {
        if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
            throw Fault("migrate: more than 2^31 bytes to exchange with one call");
        return static_cast<int>(bytes);
    };
    std::vector<int> send_bytes(size), send_offsets(size), recv_bytes(size), recv_offsets(size);
    std::size_t send_total = 0;
    std::size_t recv_total = 0;
    for (std::size_t r = 0; r < size; ++r) {
        send_offsets[r] = toCount(send_total);
        send_bytes[r] = toCount(static_cast<std::size_t>(send_particles[r]) * record);
        send_total += static_cast<std::size_t>(send_bytes[r]);
        recv_offsets[r] = toCount(recv_total);
        recv_bytes[r] = toCount(static_cast<std::size_t>(recv_particles[r]) * record);
        recv_total += static_cast<std::size_t>(recv_bytes[r]);
    }
    toCount(send_total);
    toCount(recv_total);

    std::vector<std::byte> send_buffer(send_total);
    for (std::size_t r = 0; r < size; ++r)
        detail::packColumns(store, migrating_columns, leaving[r],
                            send_buffer.data() + send_offsets[r]);
    std::vector<std::byte> recv_buffer(recv_total);
    checkMpi(MPI_Alltoallv(send_buffer.data(), send_bytes.data(), send_offsets.data(), MPI_BYTE,
                           recv_buffer.data(), recv_bytes.data(), recv_offsets.data(), MPI_BYTE,
                           comm.raw()),
             "MPI_Alltoallv");

    store.compactOwned(keep);
    std::size_t arriving_total = 0;
    for (int count : recv_particles)
        arriving_total += static_cast<std::size_t>(count);
    std::size_t next = store.numOwned();
    if (arriving_total > 0)
        store.growOwned(arriving_total);
    for (std::size_t r = 0; r < size; ++r) {
        const auto arriving = static_cast<std::size_t>(recv_particles[r]);
        detail::unpackColumns(store, migrating_columns, next, arriving,
                              recv_buffer.data() + recv_offsets[r]);
        next += arriving;
    }
    counts.received = static_cast<std::int64_t>(arriving_total);
    return counts;
}

namespace detail {

void migrateRowBytes(const Communicator& comm, std::span<const int> destination,
                     std::size_t record_bytes, std::vector<std::int32_t>& start,
                     std::vector<std::byte>& records) {
    const std::size_t rows = destination.size();
    if (start.size() != rows + 1 ||
        static_cast<std::size_t>(start.back()) * record_bytes != records.size())
        throw InternalError("migrateRows: " + std::to_string(start.size() - 1) + " rows of " +
                            std::to_string(records.size()) + " bytes for " + std::to_string(rows) +
                            " particles");
    const int me = comm.rank();
    const auto size = static_cast<std::size_t>(comm.size());
    const auto rowBytes = [&](std::size_t i) {
        return static_cast<std::size_t>(start[i + 1] - start[i]) * record_bytes;
    };
    // Per destination: its rows' lengths (records) and then their records.
    std::vector<std::vector<std::size_t>> leaving(size);
    std::vector<std::int32_t> kept_start{0};
    std::vector<std::byte> kept;
    for (std::size_t i = 0; i < rows; ++i) {
        const int d = destination[i];
        if (d < -1 || d >= comm.size())
            throw InternalError("migrateRows: destination rank " + std::to_string(d) +
                                " out of range");
        if (d == me) {
            const auto* first = records.data() + static_cast<std::size_t>(start[i]) * record_bytes;
            kept.insert(kept.end(), first, first + rowBytes(i));
            kept_start.push_back(kept_start.back() + (start[i + 1] - start[i]));
        } else if (d >= 0) {
            leaving[static_cast<std::size_t>(d)].push_back(i);
        }
    }
    std::vector<int> send_counts(2 * size, 0); // rows, bytes
    std::vector<int> send_bytes(size), send_offsets(size);
    std::size_t send_total = 0;
    for (std::size_t r = 0; r < size; ++r) {
        std::size_t bytes = leaving[r].size() * sizeof(std::int32_t);
        for (std::size_t i : leaving[r])
            bytes += rowBytes(i);
        if (send_total + bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
            throw Fault("migrateRows: more than 2^31 bytes to exchange with one call");
        send_counts[2 * r] = static_cast<int>(leaving[r].size());
        send_counts[2 * r + 1] = static_cast<int>(bytes);
        send_offsets[r] = static_cast<int>(send_total);
        send_bytes[r] = static_cast<int>(bytes);
        send_total += bytes;
    }
    std::vector<int> recv_counts(2 * size, 0);
    checkMpi(
        MPI_Alltoall(send_counts.data(), 2, MPI_INT, recv_counts.data(), 2, MPI_INT, comm.raw()),
        "MPI_Alltoall");
    std::vector<std::byte> send_buffer(send_total);
    for (std::size_t r = 0; r < size; ++r) {
        std::byte* out = send_buffer.data() + send_offsets[r];
        for (std::size_t i : leaving[r]) {
            const std::int32_t length = start[i + 1] - start[i];
            std::memcpy(out, &length, sizeof length);
            out += sizeof length;
        }
        for (std::size_t i : leaving[r]) {
            const std::size_t bytes = rowBytes(i);
            if (bytes > 0)
                std::memcpy(out, records.data() + static_cast<std::size_t>(start[i]) * record_bytes,
                            bytes);
            out += bytes;
        }
    }
    std::vector<int> recv_bytes(size), recv_offsets(size);
    std::size_t recv_total = 0;
    for (std::size_t r = 0; r < size; ++r) {
        recv_offsets[r] = static_cast<int>(recv_total);
        recv_bytes[r] = recv_counts[2 * r + 1];
        recv_total += static_cast<std::size_t>(recv_bytes[r]);
        if (recv_total > static_cast<std::size_t>(std::numeric_limits<int>::max()))
            throw Fault("migrateRows: more than 2^31 bytes to exchange with one call");
    }
    std::vector<std::byte> recv_buffer(recv_total);
    checkMpi(MPI_Alltoallv(send_buffer.data(), send_bytes.data(), send_offsets.data(), MPI_BYTE,
                           recv_buffer.data(), recv_bytes.data(), recv_offsets.data(), MPI_BYTE,
                           comm.raw()),
             "MPI_Alltoallv");
    for (std::size_t r = 0; r < size; ++r) {
        const std::byte* in = recv_buffer.data() + recv_offsets[r];
        const auto arriving = static_cast<std::size_t>(recv_counts[2 * r]);
        const std::byte* data = in + arriving * sizeof(std::int32_t);
        for (std::size_t k = 0; k < arriving; ++k) {
            std::int32_t length = 0;
            std::memcpy(&length, in + k * sizeof length, sizeof length);
            const std::size_t bytes = static_cast<std::size_t>(length) * record_bytes;
            kept.insert(kept.end(), data, data + bytes);
            data += bytes;
            kept_start.push_back(kept_start.back() + length);
        }
    }
    start = std::move(kept_start);
    records = std::move(kept);
}

} // namespace detail

} // namespace tubebed::parallel
