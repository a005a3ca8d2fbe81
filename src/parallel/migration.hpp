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

#include <cstdint>
#include <span>

namespace tubebed::parallel {

struct MigrationCounts {
    std::int64_t sent = 0;
    std::int64_t received = 0;
    std::int64_t deleted = 0;
};

// destination: one entry per owned particle (store.numOwned() before the call). Collective.
MigrationCounts migrate(const Communicator& comm, particles::ParticleStore& store,
                        std::span<const int> destination);

} // namespace tubebed::parallel
