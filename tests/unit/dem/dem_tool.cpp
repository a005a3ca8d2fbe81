// tubebed-dem-tool: the DEM jobs that are not tests (jobs/bench/dem.sh and the packing
// validation call it).
//   pack  CASE SEED OUT.dump [youngs_scale=1] [dt=1e-6] [settle_time=case's]
//         pours a bed of the paper on one rank and writes the settled bed (LIGGGHTS dump layout)
//   bench DUMP COPIES STEPS [dt=1e-6]
//         stacks COPIES copies of a settled bed in a tube long enough, runs STEPS steps on the
//         MPI ranks (axial slabs weighted by particles) and prints the time per step.
// Both print one line of key=value figures.

#include "core/error.hpp"
#include "core/timer.hpp"
#include "dem/bed_metrics.hpp"
#include "mesh/ogrid.hpp"
#include "pack_scene.hpp"
#include "parallel/communicator.hpp"
#include "parallel_driver.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace tubebed;

namespace {

double seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

std::vector<dem::BedSphere> bedOf(const particles::ParticleStore& s) {
    std::vector<dem::BedSphere> b;
    for (std::size_t i = 0; i < s.numOwned(); ++i)
        b.push_back({s.species[i], s.position[i].z(), s.radius[i]});
    return b;
}

int pack(int argc, char** argv) {
    if (argc < 5)
        throw InputError("pack CASE SEED OUT.dump [youngs_scale] [dt] [settle_time]");
    const auto& c = testing::bedCase(argv[2]);
    const auto seed = std::stoull(argv[3]);
    const Real scale = argc > 5 ? std::stod(argv[5]) : 1.0;
    const Real dt = argc > 6 ? std::stod(argv[6]) : 1e-6;
    const Real settle = argc > 7 ? std::stod(argv[7]) : c.settle_time;
    const auto s = testing::packSettings(c, seed, scale, dt);
    particles::ParticleStore store;
    dem::DemSystem::insertParticles(store, s, testing::pack_walls);
    dem::DemSystem dem(s, testing::pack_walls, store);
    dem.initialize();
    const long steps = std::lround(settle / s.time_step);
    const double t0 = seconds();
    for (long n = 0; n < steps; ++n)
        dem.step();
    const double wall = seconds() - t0;
    testing::writeDump(argv[4], store, steps);
    const auto bed = bedOf(store);
    const auto h = dem::bedHeights(bed, 0.0254);
    Real ke = dem.kineticEnergy() / static_cast<Real>(store.numOwned());
    std::printf("tubebed case%s seed=%llu dt=%.3g steps=%ld us_per_step_settling=%.2f "
                "rebuilds=%lld ke_per_particle=%.1e N=%zu %s\n",
                c.name, static_cast<unsigned long long>(seed), s.time_step, steps,
                1e6 * wall / static_cast<double>(steps),
                static_cast<long long>(dem.statistics().rebuilds), ke, store.numOwned(),
                h.format(0.0254).c_str());
    return 0;
}

// Reads a dump written by writeDump (or LIGGGHTS): id type x y z radius vx vy vz.
std::vector<particles::PlacedSphere> readDump(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        throw InputError("cannot read " + path);
    std::string line;
    while (std::getline(in, line) && line.rfind("ITEM: ATOMS", 0) != 0) {
    }
    std::vector<particles::PlacedSphere> out;
    while (std::getline(in, line)) {
        std::istringstream row(line);
        long long id;
        int type;
        double x, y, z, r;
        if (row >> id >> type >> x >> y >> z >> r)
            out.push_back({type, r, Vec3(x, y, z)});
    }
    return out;
}

int bench(int argc, char** argv) {
    if (argc < 5)
        throw InputError("bench DUMP COPIES STEPS [dt]");
    parallel::Communicator comm;
    const auto bed = readDump(argv[2]);
    const int copies = std::stoi(argv[3]);
    const long steps = std::stol(argv[4]);
    const Real dt = argc > 5 ? std::stod(argv[5]) : 1e-6;
    Real height = 0;
    for (const auto& s : bed)
        height = std::max(height, s.centre.z() + s.radius);
    const Real stride = height + 1e-3; // each copy rests 1 mm above the one below
    dem::TubeWalls walls = testing::pack_walls;
    walls.top = std::max(0.45, copies * stride + 0.01);
    auto settings = testing::packSettings(testing::bedCase("I"), 1, 1.0, dt);
    settings.insertion.batches.clear();

    mesh::OGridSpec spec;
    spec.diameter = 2 * walls.radius;
    spec.length = walls.top;
    spec.core_cells = 4;
    spec.radial_cells = 4;
    spec.axial_layers = static_cast<int>(std::ceil(walls.top / 0.009));
    const mesh::Mesh mesh = mesh::buildOGrid(spec);
    std::vector<double> layer_cost(static_cast<std::size_t>(mesh.numLayers()), 1e-3);
    std::vector<particles::PlacedSphere> all;
    for (int k = 0; k < copies; ++k)
        for (const auto& s : bed) {
            auto c = s;
            c.centre.z() += k * stride;
            all.push_back(c);
            layer_cost[static_cast<std::size_t>(mesh.layerOf(mesh.locateNearest(c.centre)))] += 1;
        }
    const auto partition = parallel::partitionSlabs(
        mesh.numLayers(), static_cast<int>(mesh.cellsPerLayer()), layer_cost, comm.size());
    particles::ParticleStore store;
    if (comm.isRoot())
        dem::DemSystem::addParticles(store, settings, all, 0);
    testing::ParallelDem run(comm, mesh, partition, settings, walls, store);
    const long warmup = std::min<long>(steps / 10, 2000);
    for (long n = 0; n < warmup; ++n)
        run.step();
    comm.barrier();
    const double t0 = seconds();
    const double c0 = cpuSeconds();
    for (long n = 0; n < steps; ++n)
        run.step();
    const double cpu = comm.max(cpuSeconds() - c0);
    comm.barrier();
    const double wall = comm.max(seconds() - t0);
    const auto n_total = static_cast<double>(all.size());
    const auto rebuilds = comm.max(static_cast<std::int64_t>(run.dem().statistics().rebuilds));
    if (comm.isRoot())
        std::printf("tubebed bench particles=%zu ranks=%d dt=%.3g steps=%ld us_per_step=%.3f "
                    "ns_per_particle_step=%.2f cpu_us_per_step=%.3f rebuilds=%lld\n",
                    all.size(), comm.size(), dt, steps, 1e6 * wall / static_cast<double>(steps),
                    1e9 * wall / (static_cast<double>(steps) * n_total),
                    1e6 * cpu / static_cast<double>(steps), static_cast<long long>(rebuilds));
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        const std::string command = argc > 1 ? argv[1] : "";
        if (command == "pack")
            return pack(argc, argv);
        if (command == "bench") {
            parallel::MpiSession mpi(argc, argv);
            return bench(argc, argv);
        }
        std::fprintf(stderr, "usage: tubebed-dem-tool pack|bench ...\n");
        return 2;
    } catch (const InputError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return exit_input_error;
    } catch (const Fault& e) {
        std::fprintf(stderr, "fault: %s\n", e.what());
        return exit_fault;
    }
}
