#include "app/simulation.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "io/mesh_file.hpp"
#include "mesh/ogrid.hpp"
#include "parallel/ghosts.hpp"
#include "parallel/migration.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

namespace tubebed::app {
namespace {

mesh::OGridSpec toOGridSpec(const config::MeshSpec& spec) {
    mesh::OGridSpec grid;
    grid.diameter = spec.diameter;
    grid.length = spec.length;
    grid.core_cells = spec.core_cells;
    grid.radial_cells = spec.radial_cells;
    grid.axial_layers = spec.axial_layers;
    grid.radial_grading = spec.radial_grading;
    grid.core_fraction = spec.core_fraction;
    return grid;
}

// Seed of the particle placement: fixed, so that every rank draws the same sequence and a run
// is reproducible; the DEM insertion will take its seed from the case.
constexpr std::uint64_t placement_seed = 20200994;

} // namespace

Simulation::Simulation(config::Case simulation_case, const parallel::Communicator& comm,
                       std::string run_dir)
    : case_(std::move(simulation_case)), comm_(comm), run_dir_(std::move(run_dir)) {}

void Simulation::run() {
    const double wall_start = wallSeconds();
    prepareRunDir();
    logInfo() << "tubebed " << TUBEBED_VERSION << ": case '" << case_.name << "' on "
              << comm_.size() << (comm_.size() == 1 ? " rank" : " ranks") << ", run folder "
              << run_dir_;
    buildMesh();
    decompose();
    checkHaloExchange();
    placeParticles();
    checkParticleExchange();
    logInfo() << "note: this version has no fluid solver or DEM yet; the run checked the mesh, "
                 "the decomposition and every communication path, and stops here";
    printSummary(wallSeconds() - wall_start);
    log().closeFile();
}

void Simulation::prepareRunDir() {
    std::error_code error;
    if (comm_.rank() == 0) {
        std::filesystem::create_directories(run_dir_, error);
        if (!error) {
            std::ofstream resolved(std::filesystem::path(run_dir_) / "case.yaml");
            resolved << config::resolvedYaml(case_);
            if (!resolved)
                error = std::make_error_code(std::errc::io_error);
        }
    }
    // Every rank must learn of a failure, or the others would wait forever in the next collective.
    const int failed = comm_.max(error ? 1 : 0);
    if (failed)
        throw InputError("cannot write the run folder '" + run_dir_ + "'" +
                         (error ? ": " + error.message() : std::string()));
    log().openFile((std::filesystem::path(run_dir_) / "log.txt").string());
}

void Simulation::buildMesh() {
    ScopedTimer timer("setup.mesh");
    const double start = wallSeconds();
    if (!case_.mesh.file.empty()) {
        mesh_.emplace(io::readMeshFile(case_.mesh.file));
        logInfo() << "mesh: read " << case_.mesh.file;
    } else {
        // Every rank builds the same mesh: cheaper than reading or broadcasting it.
        mesh_.emplace(mesh::buildOGrid(toOGridSpec(*case_.mesh.spec)));
        logInfo() << "mesh: O-grid built from the case's spec";
    }
    const mesh::MeshQuality quality = mesh_->quality();
    logInfo() << "mesh: " << quality.cells << " cells (" << mesh_->cellsPerLayer()
              << " per layer x " << mesh_->numLayers() << " layers), min volume "
              << quality.min_volume << " m^3, max aspect ratio " << quality.max_aspect_ratio
              << ", max non-orthogonality " << quality.max_non_orthogonality_deg
              << " deg, max skewness " << quality.max_skewness << " (" << wallSeconds() - start
              << " s)";
    graph_.offsets = mesh_->adjacencyOffsets();
    graph_.adjacency = mesh_->adjacency();
}

void Simulation::decompose() {
    {
        ScopedTimer timer("setup.partition");
        const double start = wallSeconds();
        if (case_.parallel.partitioner == config::Partitioner::slab) {
            partition_ = parallel::partitionSlabs(
                mesh_->numLayers(), static_cast<int>(mesh_->cellsPerLayer()), comm_.size());
        } else {
            partition_ = parallel::partitionMetis(graph_, comm_.size());
        }
        logInfo() << "partition: " << config::partitionerName(case_.parallel.partitioner) << " on "
                  << comm_.size() << " ranks (" << wallSeconds() - start << " s)";
    }
    logInfo() << parallel::report(partition_, graph_).format();
    ScopedTimer timer("setup.halo");
    halo_ = parallel::HaloPlan::build(comm_, graph_, partition_, case_.parallel.halo_depth);
}

void Simulation::checkHaloExchange() const {
    ScopedTimer timer("check.halo");
    // Each owned cell holds its global index; after the exchange every halo cell must too.
    std::vector<double> values(static_cast<std::size_t>(halo_.numLocal()), -1.0);
    for (LocalIndex i = 0; i < halo_.numOwned(); ++i)
        values[static_cast<std::size_t>(i)] = static_cast<double>(halo_.globalOf(i));
    halo_.exchange(std::span<double>(values));
    std::int64_t wrong = 0;
    for (LocalIndex i = halo_.numOwned(); i < halo_.numLocal(); ++i)
        wrong += values[static_cast<std::size_t>(i)] != static_cast<double>(halo_.globalOf(i));
    const std::int64_t total_wrong = comm_.sum(wrong);
    const std::int64_t total_halo = comm_.sum(static_cast<std::int64_t>(halo_.numHalo()));
    if (total_wrong != 0)
        throw Fault("halo exchange check: " + std::to_string(total_wrong) + " of " +
                    std::to_string(total_halo) + " halo values differ from their owner's");
    logInfo() << "halo: depth " << case_.parallel.halo_depth << ", " << total_halo
              << " halo cells in all, exchange verified";
}

void Simulation::placeParticles() {
    ScopedTimer timer("setup.particles");
    // A loose suspension filling the whole tube, so that every partition boundary has particles
    // near it; overlaps are allowed here (the DEM insertion places particles without overlap).
    // Every rank draws the same sequence and keeps the particles whose cell it owns.
    const Real radius_tube = mesh_->wallRadius();
    const Real length = mesh_->layerZ().back();
    std::mt19937_64 random(placement_seed);
    std::uniform_real_distribution<Real> unit(0.0, 1.0);
    GlobalId next_id = 0;
    for (std::size_t s = 0; s < case_.species.size(); ++s) {
        const config::Species& species = case_.species[s];
        const Real r = 0.5 * species.diameter;
        const Real volume = 4.0 / 3.0 * constants::pi * r * r * r;
        for (int n = 0; n < species.count; ++n) {
            // Uniform in the disc of radius R - r and in z between the end planes.
            const Real rho = (radius_tube - r) * std::sqrt(unit(random));
            const Real phi = 2.0 * constants::pi * unit(random);
            const Vec3 position(rho * std::cos(phi), rho * std::sin(phi),
                                r + (length - 2.0 * r) * unit(random));
            const GlobalId id = next_id++;
            const GlobalId cell = mesh_->locateNearest(position);
            if (cell < 0 || partition_.owner[static_cast<std::size_t>(cell)] != comm_.rank())
                continue;
            particles::NewParticle init;
            init.id = id;
            init.species = static_cast<std::int32_t>(s) + 1;
            init.radius = r;
            init.mass = species.density * volume;
            init.inertia = 0.4 * init.mass * r * r;
            init.position = position;
            particles_.addOwned(init);
        }
    }
    const std::int64_t total = comm_.sum(static_cast<std::int64_t>(particles_.numOwned()));
    logInfo() << "particles: " << total << " placed at random in the tube";
}

void Simulation::checkParticleExchange() {
    ScopedTimer timer("check.particles");
    const std::int64_t before = comm_.sum(static_cast<std::int64_t>(particles_.numOwned()));
    // Move every particle by up to one diameter, as a burst of DEM steps would, and hand it to
    // the rank owning its new cell.
    std::mt19937_64 random(placement_seed + static_cast<std::uint64_t>(comm_.rank()) + 1);
    std::uniform_real_distribution<Real> step(-1.0, 1.0);
    std::vector<int> destination(particles_.numOwned());
    const Real radius_tube = mesh_->wallRadius();
    const Real length = mesh_->layerZ().back();
    for (std::size_t i = 0; i < particles_.numOwned(); ++i) {
        Vec3& x = particles_.position[i];
        const Real r = particles_.radius[i];
        Vec3 moved = x + 2.0 * r * Vec3(step(random), step(random), step(random));
        const Real rho = std::hypot(moved.x(), moved.y());
        if (rho > radius_tube - r)
            moved.head<2>() *= (radius_tube - r) / rho;
        moved.z() = std::clamp(moved.z(), r, length - r);
        x = moved;
        const auto cell = mesh_->locateNearest(x);
        TUBEBED_ASSERT(cell >= 0);
        destination[i] = partition_.owner[static_cast<std::size_t>(cell)];
    }
    parallel::migrate(comm_, particles_, destination);
    const std::int64_t after = comm_.sum(static_cast<std::int64_t>(particles_.numOwned()));
    std::int64_t misplaced = 0;
    for (std::size_t i = 0; i < particles_.numOwned(); ++i)
        misplaced +=
            partition_
                .owner[static_cast<std::size_t>(mesh_->locateNearest(particles_.position[i]))] !=
            comm_.rank();
    misplaced = comm_.sum(misplaced);
    if (after != before || misplaced != 0)
        throw Fault("migration check: " + std::to_string(before) + " particles before, " +
                    std::to_string(after) + " after, " + std::to_string(misplaced) +
                    " on a rank that does not own their cell");

    // Ghosts within the interaction range; by default the largest particle diameter.
    Real distance = case_.parallel.ghost_distance;
    if (distance <= 0)
        for (const auto& species : case_.species)
            distance = std::max(distance, species.diameter);
    std::vector<parallel::CellBox> boxes(static_cast<std::size_t>(mesh_->numCells()));
    for (std::size_t c = 0; c < boxes.size(); ++c)
        boxes[c] = {mesh_->cellLo()[c], mesh_->cellHi()[c]};
    const parallel::GhostRegions regions(comm_, partition_, boxes, distance);
    parallel::GhostPlan ghosts = parallel::GhostPlan::build(comm_, particles_, regions, distance);
    ghosts_built_ = comm_.sum(static_cast<std::int64_t>(particles_.numGhosts()));

    // Newton's third law across ranks: a unit force on every ghost comes back to its owner.
    for (std::size_t i = particles_.numOwned(); i < particles_.size(); ++i)
        particles_.force[i] = Vec3(1.0, 0.0, 0.0);
    ghosts.scatterAdd(particles_);
    Real returned = 0.0;
    for (std::size_t i = 0; i < particles_.numOwned(); ++i)
        returned += particles_.force[i].x();
    const Real total_returned = comm_.sum(returned);
    if (total_returned != static_cast<Real>(ghosts_built_))
        throw Fault("ghost scatter-add check: " + std::to_string(ghosts_built_) +
                    " ghosts returned a force sum of " + std::to_string(total_returned));
    logInfo() << "particles: migration of " << after << " verified; " << ghosts_built_
              << " ghosts within " << distance << " m of another rank, scatter-add verified";
}

void Simulation::printSummary(double wall_seconds) const {
    using Count = std::int64_t;
    const std::vector<Count> owned = comm_.allgather(static_cast<Count>(particles_.numOwned()));
    const std::vector<Count> ghost = comm_.allgather(static_cast<Count>(particles_.numGhosts()));
    const std::vector<Count> halo = comm_.allgather(static_cast<Count>(halo_.numHalo()));
    std::ostringstream table;
    table << "summary:\n  rank    cells     halo  particles   ghosts\n";
    const auto report = parallel::report(partition_, graph_);
    for (int r = 0; r < comm_.size(); ++r) {
        char row[128];
        std::snprintf(row, sizeof row, "  %4d %8ld %8ld %10ld %8ld\n", r,
                      static_cast<long>(report.cells_per_part[static_cast<std::size_t>(r)]),
                      static_cast<long>(halo[static_cast<std::size_t>(r)]),
                      static_cast<long>(owned[static_cast<std::size_t>(r)]),
                      static_cast<long>(ghost[static_cast<std::size_t>(r)]));
        table << row;
    }
    logInfo() << table.str() << "timers (rank 0):\n"
              << timers().summary(wall_seconds) << "wall time " << wall_seconds << " s";
}

} // namespace tubebed::app
