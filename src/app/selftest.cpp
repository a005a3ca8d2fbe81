#include "app/selftest.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "parallel/ghosts.hpp"
#include "parallel/migration.hpp"
#include "particles/store.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <vector>

namespace tubebed::app {
namespace {

// Fixed, so that every rank draws the same sequence and a self-test is reproducible.
constexpr std::uint64_t placement_seed = 20200994;

void checkHaloExchange(const Domain& domain, const parallel::Communicator& comm, int depth) {
    ScopedTimer timer("selftest.halo");
    const parallel::HaloPlan& halo = domain.halo;
    // Each owned cell holds its global index; after the exchange every halo cell must too.
    std::vector<double> values(static_cast<std::size_t>(halo.numLocal()), -1.0);
    for (LocalIndex i = 0; i < halo.numOwned(); ++i)
        values[static_cast<std::size_t>(i)] = static_cast<double>(halo.globalOf(i));
    halo.exchange(std::span<double>(values));
    std::int64_t wrong = 0;
    for (LocalIndex i = halo.numOwned(); i < halo.numLocal(); ++i)
        wrong += values[static_cast<std::size_t>(i)] != static_cast<double>(halo.globalOf(i));
    const std::int64_t total_wrong = comm.sum(wrong);
    const std::int64_t total_halo = comm.sum(static_cast<std::int64_t>(halo.numHalo()));
    if (total_wrong != 0)
        throw Fault("halo exchange check: " + std::to_string(total_wrong) + " of " +
                    std::to_string(total_halo) + " halo values differ from their owner's");
    logInfo() << "halo: depth " << depth << ", " << total_halo
              << " halo cells in all, exchange verified";
}

// A loose suspension filling the whole tube, so that every partition boundary has particles
// near it; overlaps are allowed (only communication is tested). Every rank draws the same
// sequence and keeps the particles whose cell it owns.
void placeParticles(const config::Case& simulation_case, const Domain& domain,
                    const parallel::Communicator& comm, particles::ParticleStore& store) {
    const Real radius_tube = domain.mesh.wallRadius();
    const Real length = domain.mesh.layerZ().back();
    std::mt19937_64 random(placement_seed);
    std::uniform_real_distribution<Real> unit(0.0, 1.0);
    GlobalId next_id = 0;
    for (std::size_t s = 0; s < simulation_case.species.size(); ++s) {
        const config::Species& species = simulation_case.species[s];
        const Real r = 0.5 * species.diameter;
        const Real volume = 4.0 / 3.0 * constants::pi * r * r * r;
        for (int n = 0; n < species.count; ++n) {
            const Real rho = (radius_tube - r) * std::sqrt(unit(random));
            const Real phi = 2.0 * constants::pi * unit(random);
            const Vec3 position(rho * std::cos(phi), rho * std::sin(phi),
                                r + (length - 2.0 * r) * unit(random));
            const GlobalId id = next_id++;
            if (domain.ownerOf(position) != comm.rank())
                continue;
            particles::NewParticle particle;
            particle.id = id;
            particle.species = static_cast<std::int32_t>(s) + 1;
            particle.radius = r;
            particle.mass = species.density * volume;
            particle.inertia = 0.4 * particle.mass * r * r;
            particle.position = position;
            store.addOwned(particle);
        }
    }
    const std::int64_t total = comm.sum(static_cast<std::int64_t>(store.numOwned()));
    logInfo() << "particles: " << total << " placed at random in the tube";
}

std::int64_t checkParticleExchange(const config::Case& simulation_case, const Domain& domain,
                                   const parallel::Communicator& comm,
                                   particles::ParticleStore& store) {
    ScopedTimer timer("selftest.particles");
    const std::int64_t before = comm.sum(static_cast<std::int64_t>(store.numOwned()));
    // Move every particle by up to one diameter, as a burst of DEM steps would, and hand it to
    // the rank owning its new cell.
    std::mt19937_64 random(placement_seed + static_cast<std::uint64_t>(comm.rank()) + 1);
    std::uniform_real_distribution<Real> step(-1.0, 1.0);
    std::vector<int> destination(store.numOwned());
    const Real radius_tube = domain.mesh.wallRadius();
    const Real length = domain.mesh.layerZ().back();
    for (std::size_t i = 0; i < store.numOwned(); ++i) {
        const Real r = store.radius[i];
        Vec3 moved = store.position[i] + 2.0 * r * Vec3(step(random), step(random), step(random));
        const Real rho = std::hypot(moved.x(), moved.y());
        if (rho > radius_tube - r)
            moved.head<2>() *= (radius_tube - r) / rho;
        moved.z() = std::clamp(moved.z(), r, length - r);
        store.position[i] = moved;
        destination[i] = domain.ownerOf(moved);
        TUBEBED_ASSERT(destination[i] >= 0);
    }
    parallel::migrate(comm, store, destination);
    const std::int64_t after = comm.sum(static_cast<std::int64_t>(store.numOwned()));
    std::int64_t misplaced = 0;
    for (std::size_t i = 0; i < store.numOwned(); ++i)
        misplaced += domain.ownerOf(store.position[i]) != comm.rank();
    misplaced = comm.sum(misplaced);
    if (after != before || misplaced != 0)
        throw Fault("migration check: " + std::to_string(before) + " particles before, " +
                    std::to_string(after) + " after, " + std::to_string(misplaced) +
                    " on a rank that does not own their cell");

    // Ghosts within the interaction range; by default the largest particle diameter.
    const Real distance = simulation_case.parallel.ghost_distance > 0
                              ? simulation_case.parallel.ghost_distance
                              : simulation_case.largestParticleDiameter();
    const parallel::GhostRegions regions(comm, domain.partition, domain.cell_boxes, distance);
    parallel::GhostPlan ghosts = parallel::GhostPlan::build(comm, store, regions, distance);
    const std::int64_t ghost_count = comm.sum(static_cast<std::int64_t>(store.numGhosts()));

    // Newton's third law across ranks: a unit force on every ghost comes back to its owner.
    for (std::size_t i = store.numOwned(); i < store.size(); ++i)
        store.force[i] = Vec3(1.0, 0.0, 0.0);
    ghosts.scatterAdd(store);
    Real returned = 0.0;
    for (std::size_t i = 0; i < store.numOwned(); ++i)
        returned += store.force[i].x();
    const Real total_returned = comm.sum(returned);
    if (total_returned != static_cast<Real>(ghost_count))
        throw Fault("ghost scatter-add check: " + std::to_string(ghost_count) +
                    " ghosts returned a force sum of " + std::to_string(total_returned));
    logInfo() << "particles: migration of " << after << " verified; " << ghost_count
              << " ghosts within " << distance << " m of another rank, scatter-add verified";
    return ghost_count;
}

} // namespace

void runSelfTest(const config::Case& simulation_case, const Domain& domain,
                 const parallel::Communicator& comm) {
    const double wall_start = wallSeconds();
    checkHaloExchange(domain, comm, simulation_case.parallel.halo_depth);
    particles::ParticleStore store;
    placeParticles(simulation_case, domain, comm, store);
    checkParticleExchange(simulation_case, domain, comm, store);

    using Count = std::int64_t;
    const std::vector<Count> owned = comm.allgather(static_cast<Count>(store.numOwned()));
    const std::vector<Count> ghost = comm.allgather(static_cast<Count>(store.numGhosts()));
    const std::vector<Count> halo = comm.allgather(static_cast<Count>(domain.halo.numHalo()));
    const auto report = parallel::report(domain.partition, domain.graph);
    std::ostringstream table;
    table << "summary:\n  rank    cells     halo  particles   ghosts\n";
    for (std::size_t r = 0; r < static_cast<std::size_t>(comm.size()); ++r) {
        char row[128];
        std::snprintf(row, sizeof row, "  %4zu %8ld %8ld %10ld %8ld\n", r,
                      static_cast<long>(report.cells_per_part[r]), static_cast<long>(halo[r]),
                      static_cast<long>(owned[r]), static_cast<long>(ghost[r]));
        table << row;
    }
    const double wall = wallSeconds() - wall_start;
    logInfo() << table.str() << "self-test passed in " << wall << " s";
}

} // namespace tubebed::app
