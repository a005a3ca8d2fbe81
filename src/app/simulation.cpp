#include "app/simulation.hpp"

#include "app/coupled_run.hpp"
#include "app/run_state.hpp"
#include "config/case.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "dem/dem_system.hpp"
#include "dem/timestep.hpp"
#include "io/bed_heights.hpp"
#include "io/monitor.hpp"
#include "io/particle_writer.hpp"
#include "parallel/ghosts.hpp"
#include "parallel/migration.hpp"
#include "particles/insertion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <vector>

namespace tubebed::app {

dem::DemSettings contactSettingsFor(const config::Case& c) {
    dem::DemSettings settings;
    const Real stiffness = c.dem.stiffness_scale;
    for (const config::Species& species : c.species) {
        dem::SpeciesSettings s;
        s.name = species.name;
        s.diameter = species.diameter;
        s.density = species.density;
        s.material.youngs_modulus = stiffness * species.youngs_modulus;
        s.material.poisson_ratio = species.poisson_ratio;
        s.material.restitution = species.restitution;
        s.material.friction = species.friction;
        s.material.rolling_friction = species.rolling_friction;
        s.drag_coefficient = species.drag_coefficient;
        s.release_time = species.release_time;
        settings.species.push_back(s);
    }
    const auto wallMaterial = [stiffness](const std::optional<config::WallMaterial>& wall) {
        std::optional<dem::MaterialSettings> material;
        if (wall)
            material =
                dem::MaterialSettings{stiffness * wall->youngs_modulus, wall->poisson_ratio,
                                      wall->restitution, wall->friction, wall->rolling_friction};
        return material;
    };
    settings.walls.tube = wallMaterial(c.walls.tube);
    settings.walls.bottom = wallMaterial(c.walls.bottom);
    settings.walls.top = wallMaterial(c.walls.top);
    settings.contact_model = c.dem.contact_model;
    settings.rolling_model = c.dem.rolling_model;
    settings.time_step = c.time.dem_dt;
    settings.skin = c.dem.skin;
    settings.max_impact_speed = c.dem.max_impact_speed;
    settings.time_step_fraction = c.dem.time_step_fraction;
    settings.accept_long_time_step = c.dem.accept_long_time_step;
    settings.gravity = c.gravity;
    settings.fluid_density = c.fluid.density;
    settings.buoyancy_reduced_gravity = c.dem.buoyancy_reduced_gravity;
    settings.stand_in_drag = c.dem.stand_in_drag;
    settings.overlap_guard_fraction = c.dem.overlap_guard_fraction;
    settings.impact_guard_fraction = c.dem.impact_guard_fraction;
    settings.insertion.seed = static_cast<std::uint64_t>(c.dem.insertion_seed);
    return settings;
}

config::Case withDemStepResolved(config::Case c, std::string* how) {
    if (!c.time.dem_dt_auto)
        return c;
    dem::DemSettings settings = contactSettingsFor(c);
    settings.time_step = c.time.fluid_dt; // the limit does not depend on the step itself
    const Real limit = dem::timeStepReport(settings).largest_allowed_step;
    auto sub_steps = static_cast<long>(std::max(1.0, std::ceil(c.time.fluid_dt / limit)));
    while (c.time.fluid_dt / static_cast<Real>(sub_steps) > limit) // rounding of the quotient
        ++sub_steps;
    c.time.dem_dt = c.time.fluid_dt / static_cast<Real>(sub_steps);
    c.time.dem_dt_auto = false;
    if (how != nullptr) {
        std::ostringstream line;
        line << "time.dem_dt = auto: " << c.time.dem_dt << " s, " << sub_steps
             << " sub-steps of time.fluid_dt = " << c.time.fluid_dt << " s (the step check allows "
             << limit << " s)";
        *how = line.str();
    }
    return c;
}

dem::DemSettings demSettingsFor(const config::Case& c, Real tube_radius, Real tube_length) {
    dem::DemSettings settings = contactSettingsFor(c);

    // Automatic zones stack the species bottom-up in reverse order (the last species lowest), as
    // the paper's protocol starts with the lighter species under the heavier one.
    Real z_stack = 0.0;
    for (std::size_t s = c.species.size(); s-- > 0;) {
        const config::Species& species = c.species[s];
        if (species.count == 0)
            continue;
        dem::InsertionBatchSettings batch;
        batch.species = static_cast<int>(s) + 1;
        batch.count = species.count;
        if (species.insert_z_min == 0 && species.insert_z_max == 0) {
            batch.z_min = z_stack;
            batch.z_max =
                z_stack + particles::insertionHeight(species.count, 0.5 * species.diameter,
                                                     tube_radius, c.dem.insertion_solid_fraction);
        } else {
            batch.z_min = species.insert_z_min;
            batch.z_max = species.insert_z_max;
        }
        z_stack = std::max(z_stack, batch.z_max);
        settings.insertion.batches.push_back(batch);
    }
    // Batches were built top species last; insert in species order as the case lists them.
    std::reverse(settings.insertion.batches.begin(), settings.insertion.batches.end());
    if (z_stack > tube_length)
        throw InputError(c.source_path +
                         ": the insertion zones reach z = " + std::to_string(z_stack) +
                         " m, above the tube's top at " + std::to_string(tube_length) +
                         " m (fewer particles, set species[].insert_z_min/insert_z_max, or raise "
                         "dem.insertion_solid_fraction)");
    return settings;
}

OutputCadence outputCadence(Real interval, Real time_step, std::int64_t total_steps) {
    OutputCadence cadence;
    cadence.every = std::max<std::int64_t>(1, std::llround(interval / time_step));
    cadence.total_steps = total_steps;
    return cadence;
}

Simulation::Simulation(config::Case simulation_case, const parallel::Communicator& comm,
                       std::string run_dir, std::string restart_dir, std::string from_dir)
    : case_(std::move(simulation_case)), comm_(comm), run_dir_(std::move(run_dir)),
      restart_dir_(std::move(restart_dir)), from_dir_(std::move(from_dir)) {}

void Simulation::prepareRunDir() {
    // Only the folder and the log here: case.yaml follows once every check passed
    // (beginRunFolder), and the log of a refused start is appended to the run's own.
    std::error_code error;
    if (comm_.rank() == 0)
        std::filesystem::create_directories(run_dir_, error);
    // Every rank must learn of a failure, or the others would wait forever in a collective.
    if (comm_.max(error ? 1 : 0) != 0)
        throw InputError("cannot write the run folder '" + run_dir_ + "'" +
                         (error ? ": " + error.message() : std::string()));
    log().openFile((std::filesystem::path(run_dir_) / "log.txt").string());
}

bool Simulation::run() {
    const RunStart run_start;
    if (!case_.physics.particles && !case_.physics.fluid)
        throw InputError(case_.source_path +
                         ": physics.fluid and physics.particles are both false: nothing to run");
    if (!from_dir_.empty() && !(case_.physics.fluid && case_.physics.particles))
        throw InputError(case_.source_path +
                         ": --from starts a coupled run's flow stage; this is a " +
                         std::string(case_.physics.fluid ? "fluid-only" : "DEM-only") + " run");
    if (!restart_dir_.empty()) {
        // Refused before the run folder, the one to continue, is touched.
        const std::string path = (std::filesystem::path(restart_dir_) / "checkpoint.h5").string();
        const RunKind kind = !case_.physics.fluid       ? RunKind::dem_only
                             : !case_.physics.particles ? RunKind::fluid_only
                                                        : RunKind::coupled;
        requireRunKind(io::readCheckpoint(path), kind, path);
    }
    prepareRunDir();
    logInfo() << "tubebed " << TUBEBED_VERSION << ": case '" << case_.name << "' on "
              << comm_.size() << (comm_.size() == 1 ? " rank" : " ranks") << ", run folder "
              << run_dir_;
    for (const std::string& note : start_notes_)
        logInfo() << note;
    const Domain domain = buildDomain(case_, comm_);
    // A half that the scene switches off is not built.
    bool completed = true;
    if (case_.physics.fluid && case_.physics.particles)
        completed = runCoupled(case_, domain, comm_, particles_, run_dir_, restart_dir_, from_dir_);
    else if (case_.physics.fluid)
        completed = runFluid(case_, domain, comm_, run_dir_, restart_dir_);
    else
        completed = runDem(domain, run_start);
    const double wall = wallSeconds() - run_start.wall;
    logInfo() << "timers (rank 0):\n" << timers().summary(wall) << "wall time " << wall << " s";
    log().closeFile();
    return completed;
}

// Hands every owned particle to the rank owning its cell; a particle outside the tube is a fault.
bool demRebuildDue(dem::RebuildSchedule& schedule, const dem::DemSystem& dem,
                   const parallel::Communicator& comm) {
    if (!schedule.checkDue())
        return false;
    const dem::MotionSinceRebuild local = dem.motionSinceRebuild();
    const Vec3 largest = comm.max(Vec3(local.displacement, local.speed, 0));
    return schedule.rebuildAfter({largest.x(), largest.y()}, dem.settings().skin, dem.timeStep());
}

void refreshGhostsWithOwnedForces(parallel::GhostPlan& ghosts, dem::DemSystem& dem,
                                  particles::ParticleStore& store) {
    {
        ScopedTimer timer("dem.ghosts");
        ghosts.startGather(store);
    }
    {
        ScopedTimer timer("dem.step");
        dem.computeOwnedForces();
    }
    ScopedTimer timer("dem.ghosts");
    ghosts.finishGather(store);
}

void migrateToOwners(const Domain& domain, const parallel::Communicator& comm,
                     particles::ParticleStore& store) {
    ScopedTimer timer("dem.migrate");
    store.clearGhosts();
    std::vector<int> destination(store.numOwned());
    for (std::size_t i = 0; i < store.numOwned(); ++i) {
        destination[i] = domain.ownerOf(store.position[i]);
        if (destination[i] < 0) {
            const Vec3& x = store.position[i];
            throw Fault("particle " + std::to_string(store.id[i]) + " left the tube at (" +
                        std::to_string(x.x()) + ", " + std::to_string(x.y()) + ", " +
                        std::to_string(x.z()) + ") m");
        }
    }
    parallel::migrate(comm, store, destination);
}

namespace {

// Logs where an output interval had to be rounded to whole time steps.
void reportRounding(const char* key, Real interval, Real time_step, const OutputCadence& cadence) {
    const Real actual = static_cast<Real>(cadence.every) * time_step;
    if (std::abs(actual - interval) > 1e-9 * interval)
        logWarning() << key << " = " << interval << " s is not a whole number of DEM steps; "
                     << "writing every " << cadence.every << " steps (" << actual << " s)";
}

// The run's output: particle snapshots and monitor rows, each at its own integer cadence.
class DemOutput {
public:
    // resume_after_step ≥ 0: a restarted run, whose files keep their snapshots up to that step.
    DemOutput(const config::Case& c, const parallel::Communicator& comm, const std::string& run_dir,
              Real time_step, std::int64_t total_steps, const RunStart& run_start,
              std::int64_t resume_after_step = -1)
        : comm_(comm), run_start_(run_start),
          particles_due_(outputCadence(c.output.particles_interval, time_step, total_steps)),
          monitor_due_(outputCadence(c.output.monitor_interval, time_step, total_steps)),
          contacts_(c.output.contacts_interval) {
        ScopedTimer timer("output.open");
        reportRounding("output.particles_interval", c.output.particles_interval, time_step,
                       particles_due_);
        reportRounding("output.monitor_interval", c.output.monitor_interval, time_step,
                       monitor_due_);
        const std::filesystem::path folder(run_dir);
        const std::string particles_path = (folder / "particles.h5").string();
        const std::string yaml = config::resolvedYaml(c);
        const bool resume = resume_after_step >= 0;
        particles_ = resume ? std::make_unique<io::ParticleWriter>(comm, particles_path, yaml,
                                                                   resume_after_step)
                            : std::make_unique<io::ParticleWriter>(comm, particles_path, yaml);
        monitor_ = std::make_unique<io::MonitorWriter>(comm, (folder / "monitor.csv").string(),
                                                       resume ? io::MonitorWriter::Mode::append
                                                              : io::MonitorWriter::Mode::create);
    }

    // A restarted run: the next contact network falls due when the checkpoint says.
    void resumeAt(const io::CheckpointData& checkpoint) { contacts_.resumeFrom(checkpoint); }
    // What a checkpoint needs of the output: when the next contact network falls due.
    void addTo(io::CheckpointData& data) const { contacts_.addTo(data); }

    // Before a checkpoint (collective): every snapshot written so far committed to the file and
    // listed in the sidecar.
    void updateSidecar() {
        particles_->commit();
        particles_->updateSidecar();
    }

    bool particlesDue(std::int64_t step) const { return particles_due_.due(step); }
    bool monitorDue(std::int64_t step) const { return monitor_due_.due(step); }

    // With the contact network when output.contacts_interval has passed since the last one.
    // Collective.
    void writeParticles(std::int64_t step, const dem::DemSystem& dem,
                        const particles::ParticleStore& store) {
        ScopedTimer timer("output.particles");
        contacts_.write(*particles_, step, dem.time(), store, dem);
        logDebug() << "particles.h5: snapshot " << particles_->snapshots() << " (step " << step
                   << ", t = " << dem.time() << " s)";
    }

    // Collective (the bed heights gather every rank's particles); kinetic energy and overlap
    // are already global.
    void writeMonitor(const dem::DemSystem& dem, const particles::ParticleStore& store,
                      Real kinetic_energy, Real max_overlap_ratio) {
        ScopedTimer timer("output.monitor");
        const io::BedHeights heights = [&] {
            ScopedTimer heights_timer("output.monitor.heights");
            return io::bedHeights(comm_, store);
        }();
        io::MonitorRow row; // the fluid columns keep their defaults: no fluid in this run
        row.time = dem.time();
        row.wall_time = wallSeconds() - run_start_.wall;
        row.cpu_time = comm_.sum(cpuSeconds() - run_start_.cpu);
        row.kinetic_energy = kinetic_energy;
        row.max_overlap = max_overlap_ratio; // δ/min(r): the DEM tracks the ratio, not metres
        row.z_top = heights.z_top;
        row.z_int = heights.z_int;
        monitor_->write(row);
    }

private:
    const parallel::Communicator& comm_;
    RunStart run_start_;
    OutputCadence particles_due_;
    OutputCadence monitor_due_;
    ContactNetworkCadence contacts_;
    std::unique_ptr<io::ParticleWriter> particles_;
    std::unique_ptr<io::MonitorWriter> monitor_;
};

} // namespace

bool Simulation::runDem(const Domain& domain, const RunStart& run_start) {
    const Real tube_radius = domain.mesh.wallRadius();
    const Real tube_length = domain.mesh.layerZ().back();
    const dem::DemSettings settings = demSettingsFor(case_, tube_radius, tube_length);
    const dem::TubeWalls walls{tube_radius, domain.mesh.layerZ().front(), tube_length};
    dem::DemSystem dem(settings, walls, particles_);
    logInfo() << dem.timeStepReport().format();
    const std::filesystem::path folder(run_dir_);
    const std::string checkpoint_path = (folder / "checkpoint.h5").string();
    const bool restart = !restart_dir_.empty();
    std::optional<io::CheckpointData> start;
    if (restart) {
        const std::string path = (std::filesystem::path(restart_dir_) / "checkpoint.h5").string();
        start = io::readCheckpoint(path);
        requireRunKind(*start, RunKind::dem_only, path);
        restoreParticleArrays(*start, domain, comm_, particles_);
        dem.setClock(start->attribute("time", path), std::llround(start->attribute("step", path)));
        logInfo() << "restart from " << path << " at t = " << dem.time() << " s";
    } else {
        ScopedTimer timer("dem.insert");
        // One rank draws the whole bed, so that the bed does not depend on the rank count.
        if (comm_.rank() == 0)
            dem::DemSystem::insertParticles(particles_, settings, walls, 0);
    }
    migrateToOwners(domain, comm_, particles_);
    const std::int64_t total = comm_.sum(static_cast<std::int64_t>(particles_.numOwned()));
    if (!restart)
        logInfo() << "dem: " << total << " particles inserted";

    const Real range = dem.interactionRange();
    const parallel::GhostRegions regions(comm_, domain.partition, domain.cell_boxes, range);
    parallel::GhostPlan ghosts = parallel::GhostPlan::build(comm_, particles_, regions, range);
    dem.rebuildNeighbours();
    // A restart keeps the forces of the checkpoint: computing them again would also advance
    // the tangential springs a second time.
    if (!restart)
        dem.initialize();

    const Real t_end = case_.time.end;
    const Real dt = dem.timeStep();
    const auto total_steps = static_cast<std::int64_t>(std::ceil(t_end / dt - 1e-9));
    const std::int64_t first_step = restart ? dem.statistics().steps + 1 : 1;
    beginRunFolder(case_, comm_, run_dir_, restart ? RunStartKind::continued : RunStartKind::fresh);
    if (restart && comm_.isRoot())
        truncateRowsAfter((folder / "monitor.csv").string(), 0, dem.time());
    DemOutput output(case_, comm_, run_dir_, dt, total_steps, run_start,
                     restart ? first_step - 1 : -1);
    if (restart)
        output.resumeAt(*start);
    else {
        // The inserted bed at t = 0, with its forces, before the first step.
        output.writeParticles(0, dem, particles_);
        output.writeMonitor(dem, particles_, comm_.sum(dem.kineticEnergy()),
                            comm_.max(dem.statistics().largest_overlap_ratio));
    }
    std::int64_t rebuilds = 0;
    const auto rebuild = [&] {
        dem.storeHistory();
        migrateToOwners(domain, comm_, particles_);
        ScopedTimer timer("dem.ghosts");
        ghosts = parallel::GhostPlan::build(comm_, particles_, regions, range);
        dem.rebuildNeighbours();
        ++rebuilds;
    };
    const std::int64_t checkpoint_every =
        stepsBetweenCheckpoints(case_.output.checkpoint_interval, dt);
    const auto writeCheckpoint = [&](const char* why) {
        ScopedTimer timer("output.checkpoint");
        output.updateSidecar();
        dem.storeHistory(); // the shear history lives in the pair list between rebuilds
        io::CheckpointData data;
        data.case_yaml = config::resolvedYaml(case_);
        markRunKind(data, RunKind::dem_only);
        addParticleArrays(comm_, particles_, data);
        data.attributes["time"] = dem.time();
        data.attributes["step"] = static_cast<double>(dem.statistics().steps);
        output.addTo(data);
        io::writeCheckpoint(comm_, checkpoint_path, data);
        rebuild(); // as the restart from it does
        logInfo() << "checkpoint at t = " << dem.time() << " s (" << why
                  << "): " << checkpoint_path;
    };
    const StopSignals stop_signals;
    ProgressReporter progress(dem.time(), t_end);
    dem::RebuildSchedule schedule;
    for (std::int64_t step = first_step; step <= total_steps; ++step) {
        {
            ScopedTimer timer("dem.step");
            dem.beginStep();
        }
        if (demRebuildDue(schedule, dem, comm_))
            rebuild();
        else
            refreshGhostsWithOwnedForces(ghosts, dem, particles_);
        {
            ScopedTimer timer("dem.step");
            dem.finishStep();
        }
        if (output.particlesDue(step))
            output.writeParticles(step, dem, particles_);
        if (output.monitorDue(step)) {
            const Real kinetic = comm_.sum(dem.kineticEnergy());
            const Real overlap = comm_.max(dem.statistics().largest_overlap_ratio);
            output.writeMonitor(dem, particles_, kinetic, overlap);
            const std::string line =
                progress.update(dem.time(), static_cast<long>(step), step == total_steps);
            if (!line.empty())
                logInfo() << line << ", kinetic energy " << kinetic << " J, max overlap/r "
                          << overlap << ", rebuilds " << rebuilds;
            // Where a monitor row was just written: the restart's rows follow it without a gap.
            if (step != total_steps && stopRequested(comm_)) {
                writeCheckpoint("stop requested by a signal");
                logInfo() << "stopped at t = " << dem.time()
                          << " s on request; continue with: tubebed run CASE --restart "
                          << run_dir_;
                return false;
            }
        }
        if (checkpoint_every > 0 && step % checkpoint_every == 0 && step != total_steps)
            writeCheckpoint("every output.checkpoint_interval");
    }
    return true;
}

} // namespace tubebed::app
