// tubebed-dem-tool: the DEM jobs that are not tests (jobs/bench/dem.sh and the packing
// validation call it).
//   pack  CASE SEED OUT.dump [youngs_scale=1] [dt=1e-6] [settle_time=case's]
//         pours a bed of the paper on one rank and writes the settled bed (LIGGGHTS dump layout)
//   bench DUMP STEPS [dt=1e-6] [windows=1]
//         runs STEPS steps of a settled bed in a tube ending 11 mm above it on the MPI ranks
//         (axial slabs weighted by particles), from rest, and prints the time per step, over
//         all the steps and in the fastest of `windows` equal windows of them.
//   pour DIAMETER ALUMINA ALUMINUM SEED OUT.dump [settle_time=1.1] [dt=1e-6]
//         pours a bed as pack does, with these counts into a tube of this diameter (m), on the
//         MPI ranks, and writes it: the first stage of jobs/bench/dem.sh's large bed (50 000
//         beads in a tube ten times as wide as the paper's).
//   stack STEPS OUT.dump DUMP[*COPIES]... [dt=1e-6]
//         stacks the beds of the dumps in order from the bottom (COPIES times each), each
//         lowered until it rests on the one below, settles them for STEPS steps on the MPI
//         ranks and writes the stack; with one dump and no copies, settles that bed further
//         from rest (the large bed's later stages). The stack was the bench's large bed until
//         2026-12-24: a long column in the paper's tube keeps falling and loosening, so its
//         copies held few contacts (jobs/bench/README.md).
// A dump's box is the tube's with 0.8 mm to spare (pack_scene.hpp): bench and stack take the
// tube's radius from it.
// Each prints one line of key=value figures (stack one per tenth of its steps, too).

#include "core/error.hpp"
#include "core/timer.hpp"
#include "dem/bed_metrics.hpp"
#include "mesh/ogrid.hpp"
#include "pack_scene.hpp"
#include "parallel/communicator.hpp"
#include "parallel_driver.hpp"
#include "stack_beds.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <span>
#include <sstream>
#include <stdexcept>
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

// Reads a dump written by writeDump (or LIGGGHTS): id type x y z radius vx vy vz; the tube's
// radius from the box's x bounds when asked.
std::vector<particles::PlacedSphere> readDump(const std::string& path,
                                              Real* tube_radius = nullptr) {
    std::ifstream in(path);
    if (!in)
        throw InputError("cannot read " + path);
    std::string line;
    while (std::getline(in, line) && line.rfind("ITEM: ATOMS", 0) != 0) {
        if (line.rfind("ITEM: BOX BOUNDS", 0) == 0 && std::getline(in, line) && tube_radius) {
            std::istringstream bounds(line);
            double lo = 0, hi = 0;
            if (!(bounds >> lo >> hi) || !(hi - lo > 2 * testing::dump_box_margin))
                throw InputError(path + ": no tube in the box's x bounds '" + line + "'");
            // To the nanometre: the box's printed bounds carry the margin's rounding.
            *tube_radius = std::round((0.5 * (hi - lo) - testing::dump_box_margin) * 1e9) / 1e9;
        }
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

// The top wall of the tube a bed runs in: 11 mm above the bed, and no lower than the paper's
// 0.45 m tube.
Real tubeTopAbove(Real bed_top) {
    return std::max(0.45, bed_top + 0.011);
}

// The particles in a tube ending 11 mm above them, distributed over the ranks.
class TubeBed {
public:
    TubeBed(const parallel::Communicator& comm, const std::vector<particles::PlacedSphere>& all,
            Real dt, Real tube_radius)
        : walls_(wallsAbove(testing::topOf(all), tube_radius)), mesh_(meshFor(walls_)),
          particles_(all.size()) {
        auto settings = testing::packSettings(testing::bedCase("I"), 1, 1.0, dt);
        settings.insertion.batches.clear();
        std::vector<double> layer_cost(static_cast<std::size_t>(mesh_.numLayers()), 1e-3);
        for (const auto& s : all)
            layer_cost[static_cast<std::size_t>(mesh_.layerOf(mesh_.locateNearest(s.centre)))] += 1;
        partition_ = parallel::partitionSlabs(
            mesh_.numLayers(), static_cast<int>(mesh_.cellsPerLayer()), layer_cost, comm.size());
        if (comm.isRoot())
            dem::DemSystem::addParticles(store_, settings, all, 0);
        run_ = std::make_unique<testing::ParallelDem>(comm, mesh_, partition_, settings, walls_,
                                                      store_);
    }

    testing::ParallelDem& run() { return *run_; }
    const particles::ParticleStore& store() const { return store_; }
    std::size_t particles() const { return particles_; }
    const dem::TubeWalls& walls() const { return walls_; }

private:
    static dem::TubeWalls wallsAbove(Real bed_top, Real tube_radius) {
        dem::TubeWalls walls = testing::pack_walls;
        walls.radius = tube_radius;
        walls.top = tubeTopAbove(bed_top);
        return walls;
    }

    static mesh::Mesh meshFor(const dem::TubeWalls& walls) {
        mesh::OGridSpec spec;
        spec.diameter = 2 * walls.radius;
        spec.length = walls.top;
        spec.core_cells = 4;
        spec.radial_cells = 4;
        spec.axial_layers = static_cast<int>(std::ceil(walls.top / 0.009));
        return mesh::buildOGrid(spec);
    }

    dem::TubeWalls walls_;
    mesh::Mesh mesh_;
    std::size_t particles_;
    parallel::Partition partition_;
    particles::ParticleStore store_;
    std::unique_ptr<testing::ParallelDem> run_;
};

int bench(int argc, char** argv) {
    if (argc < 4)
        throw InputError("bench DUMP STEPS [dt] [windows]");
    parallel::Communicator comm;
    const long steps = std::stol(argv[3]);
    const Real dt = argc > 4 ? std::stod(argv[4]) : 1e-6;
    Real tube_radius = 0;
    const auto spheres = readDump(argv[2], &tube_radius);
    TubeBed bed(comm, spheres, dt, tube_radius);
    auto& run = bed.run();
    const long warmup = std::min<long>(steps / 10, 2000);
    for (long n = 0; n < warmup; ++n)
        run.step();
    // The timed steps in `windows` windows, each timed on its own (the slowest rank's), so that
    // the fastest can be taken on a host whose speed varies from second to second.
    const long windows =
        std::max<long>(1, std::min<long>(argc > 5 ? std::stol(argv[5]) : 1, steps));
    const long per_window = steps / windows;
    double best_window = std::numeric_limits<double>::infinity();
    comm.barrier();
    const double t0 = seconds();
    const double c0 = cpuSeconds();
    for (long w = 0; w < windows; ++w) {
        const double start = seconds();
        for (long n = 0; n < (w + 1 == windows ? steps - w * per_window : per_window); ++n)
            run.step();
        const double took = comm.max(seconds() - start);
        best_window = std::min(best_window, took / static_cast<double>(per_window));
    }
    const double cpu = comm.max(cpuSeconds() - c0);
    comm.barrier();
    const double wall = comm.max(seconds() - t0);
    const auto n_total = static_cast<double>(bed.particles());
    const auto rebuilds = comm.max(static_cast<std::int64_t>(run.dem().statistics().rebuilds));
    if (comm.isRoot())
        std::printf("tubebed bench particles=%zu ranks=%d dt=%.3g steps=%ld us_per_step=%.3f "
                    "ns_per_particle_step=%.2f cpu_us_per_step=%.3f rebuilds=%lld "
                    "windows=%ld best_window_us_per_step=%.3f\n",
                    bed.particles(), comm.size(), dt, steps,
                    1e6 * wall / static_cast<double>(steps),
                    1e9 * wall / (static_cast<double>(steps) * n_total),
                    1e6 * cpu / static_cast<double>(steps), static_cast<long long>(rebuilds),
                    windows, 1e6 * best_window);
    return 0;
}

// Runs the particles for `steps` steps on the ranks from rest, printing the pace and kinetic
// energy ten times, and writes them (by id) to `out`; returns them on the root rank.
std::vector<testing::DumpRow> settleAndWrite(const parallel::Communicator& comm,
                                             const std::vector<particles::PlacedSphere>& all,
                                             long steps, Real dt, Real tube_radius,
                                             const std::string& out, const char* label) {
    TubeBed bed(comm, all, dt, tube_radius);
    auto& run = bed.run();
    const long window = std::max<long>(steps / 10, 1);
    double t0 = seconds();
    std::int64_t rebuilds0 = 0;
    for (long n = 1; n <= steps; ++n) {
        run.step();
        if (n % window != 0 && n != steps)
            continue;
        const double wall = comm.max(seconds() - t0);
        const auto rebuilds = comm.sum(static_cast<std::int64_t>(run.dem().statistics().rebuilds));
        const double ke = comm.sum(run.dem().kineticEnergy());
        if (comm.isRoot())
            std::printf("tubebed %s step=%ld us_per_step=%.1f rebuilds=%lld "
                        "ke_per_particle=%.2e\n",
                        label, n, 1e6 * wall / static_cast<double>(window),
                        static_cast<long long>(rebuilds - rebuilds0),
                        ke / static_cast<double>(bed.particles()));
        std::fflush(stdout);
        rebuilds0 = rebuilds;
        t0 = seconds();
    }
    // Gathers the owned particles (id, species, radius, position, velocity) on every rank.
    const auto& s = bed.store();
    constexpr std::size_t fields = 9;
    std::vector<double> mine;
    for (std::size_t i = 0; i < s.numOwned(); ++i)
        mine.insert(mine.end(),
                    {static_cast<double>(s.id[i]), static_cast<double>(s.species[i]), s.radius[i],
                     s.position[i].x(), s.position[i].y(), s.position[i].z(), s.velocity[i].x(),
                     s.velocity[i].y(), s.velocity[i].z()});
    const auto gathered = comm.allgatherv(std::span<const double>(mine));
    std::vector<testing::DumpRow> rows;
    if (!comm.isRoot())
        return rows;
    for (std::size_t k = 0; k < gathered.size(); k += fields) {
        const double* p = &gathered[k];
        rows.push_back({static_cast<long long>(p[0]), static_cast<int>(p[1]), p[2],
                        Vec3(p[3], p[4], p[5]), Vec3(p[6], p[7], p[8])});
    }
    std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
    testing::writeDump(out, rows, steps, bed.walls().top, tube_radius);
    return rows;
}

int stack(int argc, char** argv) {
    if (argc < 5)
        throw InputError("stack STEPS OUT.dump DUMP[*COPIES]... [dt=1e-6]");
    parallel::Communicator comm;
    const long steps = std::stol(argv[2]);
    int last = argc - 1;
    Real dt = 1e-6;
    if (std::string(argv[last]).rfind("dt=", 0) == 0)
        dt = std::stod(argv[last--] + 3);
    std::vector<particles::PlacedSphere> all;
    int beds = 0;
    Real tube_radius = 0;
    for (int k = 4; k <= last; ++k) {
        std::string item = argv[k];
        int repeats = 1;
        if (const auto star = item.rfind('*'); star != std::string::npos) {
            repeats = std::stoi(item.substr(star + 1));
            item.resize(star);
        }
        const auto bed = readDump(item, &tube_radius);
        for (int r = 0; r < repeats; ++r, ++beds) {
            // A micrometre apart where closest, so that no contact starts overlapped.
            const Real shift = all.empty() ? 0.0 : testing::restingShift(all, bed) + 1e-6;
            for (auto s : bed) {
                s.centre.z() += shift;
                all.push_back(s);
            }
        }
    }
    const auto rows = settleAndWrite(comm, all, steps, dt, tube_radius, argv[3], "stack");
    Real top = 0;
    for (const auto& r : rows)
        top = std::max(top, r.position.z() + r.radius);
    if (comm.isRoot())
        std::printf("tubebed stack particles=%zu beds=%d top_stacked=%.6f top_settled=%.6f "
                    "steps=%ld\n",
                    all.size(), beds, testing::topOf(all), top, steps);
    return 0;
}

int pour(int argc, char** argv) {
    if (argc < 7)
        throw InputError("pour DIAMETER ALUMINA ALUMINUM SEED OUT.dump [settle_time] [dt]");
    parallel::Communicator comm;
    const Real tube_radius = 0.5 * std::stod(argv[2]);
    const testing::BedCase bed{"pour", std::stoi(argv[3]), std::stoi(argv[4]),
                               argc > 7 ? std::stod(argv[7]) : 1.1};
    const auto seed = std::stoull(argv[5]);
    const Real dt = argc > 8 ? std::stod(argv[8]) : 1e-6;
    if (!(tube_radius > 0) || bed.alumina < 0 || bed.aluminum < 0 || !(bed.settle_time > 0))
        throw InputError("pour: the diameter and settle time must be > 0, the counts >= 0");
    const auto settings = testing::packSettings(bed, seed, 1.0, dt, tube_radius);
    particles::ParticleStore store;
    dem::TubeWalls walls = testing::pack_walls;
    walls.radius = tube_radius;
    dem::DemSystem::insertParticles(store, settings, walls);
    std::vector<particles::PlacedSphere> all;
    for (std::size_t i = 0; i < store.numOwned(); ++i)
        all.push_back({store.species[i], store.radius[i], store.position[i]});
    const long steps = std::lround(bed.settle_time / dt);
    const auto rows = settleAndWrite(comm, all, steps, dt, tube_radius, argv[6], "pour");
    if (comm.isRoot()) {
        std::vector<dem::BedSphere> settled;
        for (const auto& r : rows)
            settled.push_back({r.species, r.position.z(), r.radius});
        std::printf("tubebed pour particles=%zu diameter=%.4g steps=%ld %s\n", all.size(),
                    2 * tube_radius, steps,
                    dem::bedHeights(settled, 2 * tube_radius).format(2 * tube_radius).c_str());
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        const std::string command = argc > 1 ? argv[1] : "";
        if (command == "pack")
            return pack(argc, argv);
        if (command == "bench" || command == "stack" || command == "pour") {
            parallel::MpiSession mpi(argc, argv);
            if (command == "pour")
                return pour(argc, argv);
            return command == "bench" ? bench(argc, argv) : stack(argc, argv);
        }
        std::fprintf(stderr, "usage: tubebed-dem-tool pack|bench|stack|pour ...\n");
        return 2;
    } catch (const InputError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return exit_input_error;
    } catch (const Fault& e) {
        std::fprintf(stderr, "fault: %s\n", e.what());
        return exit_fault;
    } catch (const std::logic_error& e) { // std::stol on a non-number, an unknown bed case
        std::fprintf(
            stderr,
            "error: bad argument (%s); usage:\n"
            "  tubebed-dem-tool pack CASE SEED OUT.dump [youngs_scale] [dt] [settle_time]\n"
            "  tubebed-dem-tool bench DUMP STEPS [dt] [windows]\n"
            "  tubebed-dem-tool stack STEPS OUT.dump DUMP[*COPIES]... [dt=1e-6]\n"
            "  tubebed-dem-tool pour DIAMETER ALUMINA ALUMINUM SEED OUT.dump [settle_time] "
            "[dt]\n",
            e.what());
        return exit_input_error;
    }
}
