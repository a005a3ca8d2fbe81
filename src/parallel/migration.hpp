#pragma once
// Particle migration: every owned particle gets a destination rank (its own rank = stays,
// -1 = deleted, e.g. it left through the outlet) and moves there with all its columns,
// contact history included. Ghosts are cleared first (they are rebuilt after migration).
// Counts go through MPI_Alltoall (one int per rank pair: negligible at the rank counts of
// this code, and a repartition may send particles to any rank), the particles through
// MPI_Alltoallv of packed bytes. Stayers keep their order; arrivals are appended in
// source-rank order, so the result is deterministic.

#include "parallel/communicator.hpp"
#include "particles/store.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

namespace tubebed::parallel {

struct MigrationCounts {
    std::int64_t sent = 0;
    std::int64_t received = 0;
    std::int64_t deleted = 0;
};

// destination: one entry per owned particle (store.numOwned() before the call). Collective.
MigrationCounts migrate(const Communicator& comm, particles::ParticleStore& store,
                        std::span<const int> destination);

namespace detail {
// migrateRows on raw records of record_bytes each.
void migrateRowBytes(const Communicator& comm, std::span<const int> destination,
                     std::size_t record_bytes, std::vector<std::int32_t>& start,
                     std::vector<std::byte>& records);
} // namespace detail

// Rows of records, one row per owned particle (row i: records[start[i], start[i+1])), moved as
// migrate() with the same destinations moves the particles, so that row i stays the row of
// owned particle i: stayers first in their order, then arrivals by source rank. Collective.
template <class Record>
requires std::is_trivially_copyable_v<Record>
void migrateRows(const Communicator& comm, std::span<const int> destination,
                 std::vector<std::int32_t>& start, std::vector<Record>& records) {
    std::vector<std::byte> bytes(records.size() * sizeof(Record));
    if (!bytes.empty())
        std::memcpy(bytes.data(), records.data(), bytes.size());
    detail::migrateRowBytes(comm, destination, sizeof(Record), start, bytes);
    records.resize(bytes.size() / sizeof(Record));
    if (!bytes.empty())
        std::memcpy(records.data(), bytes.data(), bytes.size());
}

} // namespace tubebed::parallel
