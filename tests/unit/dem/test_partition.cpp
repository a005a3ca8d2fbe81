// Partition independence (validation 5), on 2 ranks: the paper's case I bed (150 + 150) in
// the tube-4k mesh, run on one rank (every rank computes that reference itself), on 2 axial
// slabs and on a METIS 2-way partition, both cut through the bed (weighted by its particles).
//  - From a dense settled pack, at the real moduli and Δt = 1e-6 s: the first 1000 steps.
//  - A whole pour (insertion, buoyancy-reduced gravity and stand-in drag, softened moduli so
//    that it takes seconds): the settled heights.
// Tolerance: none. Cross-rank pairs are computed on both sides in the orientation of the lower
// id and every particle sums its contacts in partner-id order (dem_system.hpp), so positions,
// velocities and spins must be bit-identical to the one-rank run; that is stricter than the
// issue's "round-off for 1000 steps, heights within the seed scatter" (the scatter over three
// seeds is printed for the record).

#include "core/error.hpp"
#include "dem/bed_metrics.hpp"
#include "dem/dem_system.hpp"
#include "dem_test_setup.hpp"
#include "mesh/ogrid.hpp"
#include "parallel_driver.hpp"
#include "particles/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <map>
#include <random>

namespace tubebed {
namespace {

using parallel::Communicator;

const mesh::Mesh& tube4k() {
    static const mesh::Mesh m = [] {
        mesh::OGridSpec spec;
        spec.diameter = 0.0254;
        spec.length = 0.45;
        spec.core_cells = 4;
        spec.radial_cells = 4;
        spec.axial_layers = 50;
        return mesh::buildOGrid(spec);
    }();
    return m;
}

const dem::TubeWalls walls{0.0127, 0.0, 0.45};

// Case I poured as the peer LIGGGHTS runs do: aluminum low, alumina above, 33 % solid.
dem::DemSettings pourSettings(Real youngs_scale, std::uint64_t seed) {
    dem::DemSettings s = testing::paperSettings(0.5, 0.5);
    for (auto& sp : s.species)
        sp.material.youngs_modulus *= youngs_scale;
    s.walls.tube = s.walls.bottom = s.walls.top = s.species[0].material; // alumina walls
    s.gravity = Vec3(0, 0, -9.81);
    s.buoyancy_reduced_gravity = true;
    s.stand_in_drag = true;
    // 5 % of the Hertz time (2.5 times the default limit, so accepted explicitly): the
    // restitution is then good to 2 % (test_dem_restitution), which does not matter here.
    s.time_step = 0.05 * dem::timeStepReport(s).min_hertz_time;
    s.accept_long_time_step = true;
    s.skin = 2e-3; // the softened pour moves 10 µm a step: rebuild every few hundred steps
    const Real h2 = particles::insertionHeight(150, s.species[1].radius(), walls.radius, 0.33);
    const Real h1 = particles::insertionHeight(150, s.species[0].radius(), walls.radius, 0.33);
    s.insertion.seed = seed;
    s.insertion.batches = {{2, 150, 0.0, h2}, {1, 150, h2 + 0.01, h2 + 0.01 + h1}};
    return s;
}

struct State {
    std::map<GlobalId, std::array<Real, 9>> particles; // x, v, ω by id
};

State gatherState(const Communicator& comm, const particles::ParticleStore& store) {
    std::vector<std::int64_t> ids;
    std::vector<double> values;
    for (std::size_t i = 0; i < store.numOwned(); ++i) {
        ids.push_back(store.id[i]);
        for (const Vec3* v : {&store.position[i], &store.velocity[i], &store.omega[i]})
            for (int d = 0; d < 3; ++d)
                values.push_back((*v)[d]);
    }
    const auto all_ids = comm.allgatherv(std::span<const std::int64_t>(ids));
    const auto all_values = comm.allgatherv(std::span<const double>(values));
    State state;
    for (std::size_t k = 0; k < all_ids.size(); ++k) {
        std::array<Real, 9> a;
        std::copy_n(all_values.begin() + static_cast<std::ptrdiff_t>(9 * k), 9, a.begin());
        state.particles[all_ids[k]] = a;
    }
    return state;
}

// Number of particles that differ in any bit; all the state is compared.
int countDifferent(const State& a, const State& b) {
    if (a.particles.size() != b.particles.size())
        return -1;
    int different = 0;
    for (const auto& [id, values] : a.particles) {
        const auto it = b.particles.find(id);
        if (it == b.particles.end() || it->second != values)
            ++different;
    }
    return different;
}

dem::BedHeights heightsOf(const State& state, const particles::ParticleStore& reference_species,
                          const dem::DemSettings& s) {
    std::map<GlobalId, int> species;
    for (std::size_t i = 0; i < reference_species.numOwned(); ++i)
        species[reference_species.id[i]] = reference_species.species[i];
    std::vector<dem::BedSphere> spheres;
    for (const auto& [id, v] : state.particles) {
        const int sp = species.at(id);
        spheres.push_back({sp, v[2], s.species[static_cast<std::size_t>(sp - 1)].radius()});
    }
    return dem::bedHeights(spheres, 2 * walls.radius);
}

// Partitions cut through the bed: cost per layer / cell = its particles (plus a floor).
parallel::Partition partitionThrough(bool metis, const State& bed) {
    const auto& m = tube4k();
    std::vector<double> cell_weight(static_cast<std::size_t>(m.numCells()), 0.01);
    for (const auto& [id, v] : bed.particles)
        cell_weight[static_cast<std::size_t>(m.locateNearest(Vec3(v[0], v[1], v[2])))] += 1;
    if (metis) {
        parallel::CsrGraph graph;
        graph.offsets = m.adjacencyOffsets();
        graph.adjacency = m.adjacency();
        return parallel::partitionMetis(graph, 2, cell_weight);
    }
    std::vector<double> layer_cost(static_cast<std::size_t>(m.numLayers()), 0);
    for (std::size_t c = 0; c < cell_weight.size(); ++c)
        layer_cost[static_cast<std::size_t>(m.layerOf(static_cast<GlobalId>(c)))] += cell_weight[c];
    return parallel::partitionSlabs(m.numLayers(), static_cast<int>(m.cellsPerLayer()), layer_cost,
                                    2);
}

// One-rank pour on this rank alone: the store holds every particle.
void pourAlone(const dem::DemSettings& s, particles::ParticleStore& store, long steps) {
    dem::DemSystem::insertParticles(store, s, walls);
    dem::DemSystem dem(s, walls, store);
    dem.initialize();
    for (long n = 0; n < steps; ++n)
        dem.step();
}

State stateOf(const particles::ParticleStore& store) {
    State st;
    for (std::size_t i = 0; i < store.numOwned(); ++i) {
        std::array<Real, 9> a;
        for (int d = 0; d < 3; ++d) {
            a[static_cast<std::size_t>(d)] = store.position[i][d];
            a[static_cast<std::size_t>(3 + d)] = store.velocity[i][d];
            a[static_cast<std::size_t>(6 + d)] = store.omega[i][d];
        }
        st.particles[store.id[i]] = a;
    }
    return st;
}

constexpr Real softening = 1.0 / 1e4; // E = 30 MPa and 7.1 MPa (LIGGGHTS needs > 5 MPa)
constexpr Real pour_time = 0.8;       // s: the peer LIGGGHTS settling time for case I

// The one-rank softened pour of seed 1, computed once per process (both tests start from it).
const particles::ParticleStore& settledAlone() {
    static const particles::ParticleStore store = [] {
        const auto s = pourSettings(softening, 1);
        particles::ParticleStore st;
        pourAlone(s, st, std::lround(pour_time / s.time_step));
        return st;
    }();
    return store;
}

TEST(DemPartition, DensePackFirst1000StepsAreIdenticalOnAnyPartition) {
    Communicator comm;
    // The dense pack: a softened pour, then the real moduli at the peers' step.
    const particles::ParticleStore& settled = settledAlone();
    dem::DemSettings real = pourSettings(1.0, 1);
    real.time_step = 1e-6;
    real.accept_long_time_step = true;
    const State start = stateOf(settled);

    // One rank (on every rank).
    particles::ParticleStore alone = settled;
    {
        dem::DemSystem dem(real, walls, alone);
        dem.initialize();
        for (int n = 0; n < 1000; ++n)
            dem.step();
    }
    const State reference = stateOf(alone);
    ASSERT_GT(countDifferent(start, reference), 0) << "the pack must move in 1000 steps";

    for (bool metis : {false, true}) {
        const auto partition = partitionThrough(metis, start);
        particles::ParticleStore store;
        if (comm.isRoot())
            store = settled;
        testing::ParallelDem run(comm, tube4k(), partition, real, walls, store);
        const auto owned = comm.allgather(static_cast<int>(store.numOwned()));
        for (int n = 0; n < 1000; ++n)
            run.step();
        const int different = countDifferent(gatherState(comm, store), reference);
        if (comm.isRoot())
            std::printf("%s: owned %d + %d, ghosts here %zu, rebuilds %lld, particles differing "
                        "from one rank after 1000 steps: %d\n",
                        metis ? "METIS" : "slabs", owned[0], owned[1], store.numGhosts(),
                        static_cast<long long>(run.dem().statistics().rebuilds), different);
        EXPECT_GT(std::min(owned[0], owned[1]), 50) << "the partition must cut the bed";
        EXPECT_EQ(different, 0) << (metis ? "METIS" : "slabs");
    }
}

// The application refreshes the ghosts while it computes the forces that read none
// (DemSystem::computeOwnedForces: the pairs of two owned particles), then the pairs with a
// ghost and the walls. On 2 slabs through the dense pack, that must give the trajectories of the
// refresh first and all the forces after, to the bit (tolerance: none), with ghosts on both
// sides of the cut.
TEST(DemPartition, OwnedForcesDuringTheGhostRefreshGiveTheTrajectoriesOfTheRefreshFirst) {
    Communicator comm;
    dem::DemSettings real = pourSettings(1.0, 1);
    real.time_step = 1e-6;
    real.accept_long_time_step = true;
    const particles::ParticleStore& settled = settledAlone();
    const auto partition = partitionThrough(false, stateOf(settled));
    const auto run = [&](bool overlap, std::size_t* ghosts) {
        particles::ParticleStore store;
        if (comm.isRoot())
            store = settled;
        testing::ParallelDem dem(comm, tube4k(), partition, real, walls, store);
        dem.setOverlap(overlap);
        for (int n = 0; n < 1000; ++n)
            dem.step();
        *ghosts = store.numGhosts();
        return gatherState(comm, store);
    };
    std::size_t ghosts = 0;
    const State overlapped = run(true, &ghosts);
    const State plain = run(false, &ghosts);
    EXPECT_GT(comm.sum(static_cast<int>(ghosts)), 20) << "the cut must have ghosts";
    ASSERT_GT(countDifferent(stateOf(settled), plain), 0) << "the pack must move";
    EXPECT_EQ(countDifferent(overlapped, plain), 0);
}

// Part of a step's forces taken on the old lists cannot be finished on new ones, nor left
// unfinished: a rebuild or a new step between computeOwnedForces() and finishStep() is refused.
TEST(DemPartition, RebuildAfterOwnedForcesIsRefused) {
    particles::ParticleStore store = settledAlone();
    dem::DemSettings real = pourSettings(1.0, 1);
    real.time_step = 1e-6;
    real.accept_long_time_step = true;
    dem::DemSystem dem(real, walls, store);
    dem.initialize();
    dem.beginStep();
    dem.computeOwnedForces();
    EXPECT_THROW(dem.beginStep(), InternalError); // nor may a new step start
    dem.storeHistory();
    EXPECT_THROW(dem.rebuildNeighbours(), InternalError);
    dem.finishStep(); // and the step still finishes
    dem.storeHistory();
    EXPECT_NO_THROW(dem.rebuildNeighbours());
}

// The pair and wall loops take a path of their own when every particle has its species' radius
// and mass (blocks of one species pair, the constants given once): one particle of another
// radius, far above the bed, sends the same bed down the path with per-contact constants.
// Tolerance: none, both paths must give the bed the same trajectories to the bit (each rank runs
// this alone).
TEST(DemPartition, PerSpeciesBlocksGiveTheTrajectoriesOfPerContactConstants) {
    const particles::ParticleStore& settled = settledAlone();
    dem::DemSettings real = pourSettings(1.0, 1);
    real.time_step = 1e-6;
    real.accept_long_time_step = true;
    const auto run = [&](particles::ParticleStore store) {
        dem::DemSystem dem(real, walls, store);
        dem.initialize();
        for (int n = 0; n < 1000; ++n)
            dem.step();
        return stateOf(store);
    };
    const State per_species = run(settled);

    particles::ParticleStore with_odd_one = settled;
    GlobalId last_id = 0;
    for (std::size_t i = 0; i < settled.numOwned(); ++i)
        last_id = std::max(last_id, settled.id[i]);
    particles::NewParticle odd =
        testing::particleOf(real, 1, last_id + 1, Vec3(0, 0, 0.3), Vec3::Zero());
    odd.radius *= 1 + 1e-6;
    with_odd_one.addOwned(odd);
    State per_contact = run(with_odd_one);
    ASSERT_EQ(per_contact.particles.erase(last_id + 1), 1U);

    ASSERT_GT(countDifferent(stateOf(settled), per_species), 0) << "the pack must move";
    EXPECT_EQ(countDifferent(per_species, per_contact), 0);
}

// The block path takes, of the pairs apart at a rebuild, only those whose gap the particles'
// motion since could have closed (DemSystem::closableGap). The one-pair-at-a-time path takes
// every candidate; with a rolling law of zero coefficient it adds exact zeros to the same
// forces. The settled bed is shaken so that contacts open and close between rebuilds: the
// trajectories must be the same to the bit (tolerance: none), and pairs apart at a rebuild
// must have closed, or the test would not test the skip.
TEST(DemPartition, PairsSkippedAsTooFarToCloseGiveTheTrajectoriesOfTakingEveryPair) {
    const particles::ParticleStore& settled = settledAlone();
    particles::ParticleStore shaken = settled;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<Real> unit(-1, 1);
    for (std::size_t i = 0; i < shaken.numOwned(); ++i) // 0.1 m/s: contacts open and close
        shaken.velocity[i] = 0.1 * Vec3(unit(rng), unit(rng), unit(rng));
    const auto run = [&](const std::string& rolling_model, std::int64_t* contacts_started,
                         std::int64_t* rebuilds) {
        dem::DemSettings s = pourSettings(softening, 1);
        s.rolling_model = rolling_model; // every species' rolling friction is 0
        s.skin = 5e-4;                   // several rebuilds, each with pairs apart to skip
        particles::ParticleStore store = shaken;
        dem::DemSystem dem(s, walls, store);
        dem.initialize();
        for (int n = 0; n < 3000; ++n)
            dem.step();
        *contacts_started = dem.statistics().contacts_started;
        *rebuilds = dem.statistics().rebuilds;
        return stateOf(store);
    };
    std::int64_t started = 0, rebuilds = 0, started_every = 0, rebuilds_every = 0;
    const State skipping = run("none", &started, &rebuilds);
    const State every_pair = run("constant_torque", &started_every, &rebuilds_every);
    EXPECT_GT(started, 100) << "contacts must start between rebuilds";
    EXPECT_GT(rebuilds, 3);
    EXPECT_EQ(started, started_every);
    EXPECT_EQ(countDifferent(skipping, every_pair), 0);
}

TEST(DemPartition, WholePourSettlesIdenticallyOnAnyPartition) {
    Communicator comm;
    const auto s = pourSettings(softening, 1);
    const long steps = std::lround(pour_time / s.time_step);
    const particles::ParticleStore& alone = settledAlone();
    const State reference = stateOf(alone);
    const auto h_ref = heightsOf(reference, alone, s);

    // Seed-to-seed scatter (seeds 2 and 3, one per rank, for the record).
    particles::ParticleStore other;
    pourAlone(pourSettings(softening, comm.rank() == 0 ? 2 : 3), other, steps);
    const auto h_other = heightsOf(stateOf(other), other, s);
    const auto tops = comm.allgather(h_other.top_a);
    if (comm.isRoot())
        std::printf("one rank, seeds 1/2/3: z_top,A/D = %.3f / %.3f / %.3f (%s)\n",
                    h_ref.top_a / 0.0254, tops[0] / 0.0254, tops[1] / 0.0254,
                    h_ref.format(0.0254).c_str());

    for (bool metis : {false, true}) {
        const auto partition = partitionThrough(metis, reference);
        particles::ParticleStore store;
        if (comm.isRoot())
            dem::DemSystem::insertParticles(store, s, walls);
        testing::ParallelDem run(comm, tube4k(), partition, s, walls, store);
        for (long n = 0; n < steps; ++n)
            run.step();
        const State state = gatherState(comm, store);
        const auto h = heightsOf(state, alone, s);
        if (comm.isRoot())
            std::printf("%s pour: %s; particles differing from one rank: %d\n",
                        metis ? "METIS" : "slabs", h.format(0.0254).c_str(),
                        countDifferent(state, reference));
        EXPECT_EQ(countDifferent(state, reference), 0);
        EXPECT_EQ(h.top_a, h_ref.top_a);
        EXPECT_EQ(h.interface_a, h_ref.interface_a);
    }
}

} // namespace
} // namespace tubebed
