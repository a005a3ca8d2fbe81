#include "app/physics_report.hpp"

#include "app/coupled_run.hpp"
#include "app/domain.hpp"
#include "app/simulation.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "dem/dem_system.hpp"
#include "dem/timestep.hpp"
#include "fields/local_mesh.hpp"
#include "fluid/fluid_solver.hpp"
#include "io/case_mesh.hpp"
#include "mesh/mesh.hpp"
#include "parallel/ghosts.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <vector>

namespace tubebed::app {

namespace {

// Steps left out (preconditioner set-up, first neighbour lists) and steps timed: enough to
// average the pressure solves' 1–3 iterations, short enough for a check.
constexpr int warmup_steps = 2;
constexpr int timed_fluid_steps = 10;
constexpr int timed_dem_steps = 200;

// Wall milliseconds per step of each phase: the median over the timed steps (a step that the
// machine's other work preempted does not count), of the busiest rank (the others wait for it).
struct PhaseCosts {
    double fluid = 0, dem = 0, void_fraction = 0, forces = 0, total = 0;
};

double median(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    return values.empty() ? 0.0 : values[values.size() / 2];
}

// Runs the coupled scene for a few steps from its inserted bed; the case may differ from the
// user's by one switched-off force.
PhaseCosts calibrateCoupled(const config::Case& c, const Domain& domain,
                            const parallel::Communicator& comm) {
    particles::ParticleStore store;
    CoupledLoop loop(c, domain, comm, store);
    for (int k = 0; k < warmup_steps; ++k)
        loop.step();
    std::vector<double> fluid, dem, void_fraction, forces, total;
    for (int k = 0; k < timed_fluid_steps; ++k) {
        timers().clear();
        const double start = wallSeconds();
        loop.step();
        const TimerRegistry& t = timers();
        fluid.push_back(comm.max(t.seconds("fluid.step")));
        dem.push_back(
            comm.max(t.seconds("dem.step") + t.seconds("dem.ghosts") + t.seconds("dem.migrate")));
        void_fraction.push_back(comm.max(t.seconds("coupling.void_fraction")));
        forces.push_back(comm.max(t.seconds("coupling.forces")));
        total.push_back(comm.max(wallSeconds() - start));
    }
    return {1e3 * median(fluid), 1e3 * median(dem), 1e3 * median(void_fraction),
            1e3 * median(forces), 1e3 * median(total)};
}

double calibrateFluid(const config::Case& c, const Domain& domain,
                      const parallel::Communicator& comm) {
    const fields::LocalMesh local(domain.mesh, domain.partition, domain.halo, comm);
    fluid::FluidSettings settings = fluidSettingsFor(c);
    settings.inlet_velocity = c.fluid.inlet_velocity;
    fluid::FluidSolver solver(local, settings);
    solver.setVelocity(fields::VectorField(static_cast<std::size_t>(local.numLocal()),
                                           settings.inlet_velocity * -c.gravity.normalized()));
    for (int k = 0; k < warmup_steps; ++k)
        solver.step();
    const double start = wallSeconds();
    for (int k = 0; k < timed_fluid_steps; ++k)
        solver.step();
    return comm.max(wallSeconds() - start) * 1e3 / timed_fluid_steps;
}

double calibrateDem(const config::Case& c, const Domain& domain,
                    const parallel::Communicator& comm) {
    const Real radius = domain.mesh.wallRadius(), length = domain.mesh.layerZ().back();
    const dem::DemSettings settings = demSettingsFor(c, radius, length);
    const dem::TubeWalls walls{radius, domain.mesh.layerZ().front(), length};
    particles::ParticleStore store;
    dem::DemSystem dem(settings, walls, store);
    if (comm.rank() == 0)
        dem::DemSystem::insertParticles(store, settings, walls, 0);
    migrateToOwners(domain, comm, store);
    const Real range = dem.interactionRange();
    const parallel::GhostRegions regions(comm, domain.partition, domain.cell_boxes, range);
    parallel::GhostPlan ghosts = parallel::GhostPlan::build(comm, store, regions, range);
    dem.rebuildNeighbours();
    dem.initialize();
    double start = 0;
    dem::RebuildSchedule schedule; // as the runs check
    for (int step = 0; step < warmup_steps + timed_dem_steps; ++step) {
        if (step == warmup_steps)
            start = wallSeconds();
        dem.beginStep();
        if (demRebuildDue(schedule, dem, comm)) {
            dem.storeHistory();
            migrateToOwners(domain, comm, store);
            ghosts = parallel::GhostPlan::build(comm, store, regions, range);
            dem.rebuildNeighbours();
        } else
            refreshGhostsWithOwnedForces(ghosts, dem, store);
        dem.finishStep();
    }
    return comm.max(wallSeconds() - start) * 1e3 / timed_dem_steps;
}

std::string milliseconds(double ms) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.2f ms", std::max(ms, 0.0));
    return text;
}

// A force's cost: the forces phase with it against without it (what switching it off saves).
std::string marginal(double with, double without) {
    // Below a tenth of a millisecond the difference is within the timers' step-to-step noise.
    constexpr double noise_ms = 0.1;
    const double saved = with - without;
    return saved < noise_ms ? "below 0.1 ms (within noise)" : milliseconds(saved) + " saved off";
}

} // namespace

void checkBeforeRun(const config::Case& c) {
    if (!c.physics.fluid && !c.physics.particles)
        throw InputError(c.source_path +
                         ": physics.fluid and physics.particles are both false: nothing to run");
    const mesh::Mesh mesh = io::loadCaseMesh(c.mesh);
    checkSpeciesFit(c, mesh);
    if (c.physics.fluid)
        fluidSettingsFor(c);
    if (c.physics.particles)
        dem::checkTimeStep(demSettingsFor(c, mesh.wallRadius(), mesh.layerZ().back()));
    if (c.physics.fluid && c.physics.particles)
        checkCouplingKeys(c);
}

std::string physicsReport(const config::Case& c, const parallel::Communicator& comm, bool measure) {
    std::ostringstream out;
    std::vector<std::string> warnings;
    int particles = 0;
    Real largest_friction = 0, smallest_density_ratio = 1e300;
    for (const config::Species& s : c.species) {
        particles += s.count;
        largest_friction = std::max(largest_friction, s.friction);
        smallest_density_ratio = std::min(smallest_density_ratio, s.density / c.fluid.density);
    }
    const bool fluid = c.physics.fluid, dem = c.physics.particles, coupled = fluid && dem;
    const char* what = coupled ? "coupled CFD-DEM" : fluid ? "fluid only" : "DEM only";
    out << "# ---- physics of this scene (" << what << ")\n";
    out << "# fluid: "
        << (fluid ? "on, PISO with " + std::to_string(c.fluid.correctors) + " correctors, " +
                        c.fluid.convection + " convection"
                  : std::string("not built"))
        << "\n";
    out << "# particles: "
        << (dem ? "on, " + std::to_string(particles) + " of " + std::to_string(c.species.size()) +
                      " species, " + c.dem.contact_model + " contacts"
                : std::string("not built"))
        << "\n";
    if (dem) {
        out << "# rotation and contact history: on (tangential springs with the Coulomb limit, "
               "largest friction "
            << largest_friction << ")\n";
        if (largest_friction == 0)
            warnings.push_back("every species has friction 0: rotation and the tangential "
                               "contact history are computed but exert no force");
    }
    if (coupled) {
        out << "# drag: " << c.coupling.drag << ", " << c.coupling.drag_treatment << "\n";
        out << "# pressure gradient force: " << (c.coupling.pressure_gradient_force ? "on" : "off")
            << "\n";
        out << "# viscous force: " << (c.coupling.viscous_force ? "on" : "off") << "\n";
        out << "# virtual mass: "
            << (c.coupling.virtual_mass ? "on, form " + c.coupling.virtual_mass_form +
                                              ", treatment " + c.coupling.virtual_mass_treatment
                                        : std::string("off"))
            << "\n";
        out << "# void fraction: " << c.coupling.void_fraction << ", "
            << (c.coupling.two_way ? "two-way" : "one-way") << " coupling\n";
        if (c.coupling.virtual_mass && smallest_density_ratio > 100)
            warnings.push_back("virtual mass is on, but its added mass is under 0.5 % of every "
                               "particle's mass (rho_p/rho_f > 100)");
    }
    if (fluid && !dem && particles > 0)
        warnings.push_back("physics.particles is false: the species' counts (" +
                           std::to_string(particles) + " particles) have no effect");
    if (coupled && particles == 0)
        warnings.push_back("no particle is inserted: physics.particles: false runs the fluid "
                           "alone without building the DEM and the coupling");
    if (!fluid && dem && (c.coupling.virtual_mass || c.coupling.drag_treatment != "explicit"))
        out << "# (coupling keys have no effect: there is no fluid)\n";
    if (coupled && c.fluid.inlet_velocity == 0 && c.time.settle == 0)
        warnings.push_back("fluid.inlet_velocity is 0 and there is no settling stage: the fluid "
                           "only answers the particles");

    if (measure) {
        out << "# ---- cost per step, measured on " << comm.size()
            << (comm.size() == 1 ? " rank" : " ranks") << ": "
            << (coupled ? "the median of " + std::to_string(timed_fluid_steps) +
                              " steps from the inserted bed (a settled bed has more contacts: "
                              "the DEM's share grows); each optional force by a run without it"
                : fluid ? std::to_string(timed_fluid_steps) + " fluid steps"
                        : std::to_string(timed_dem_steps) + " DEM steps from the inserted bed")
            << "\n";
        const LogLevel level = log().level();
        log().setLevel(LogLevel::warning); // the calibration's own log stays quiet
        const Domain domain = buildDomain(c, comm);
        if (coupled) {
            const PhaseCosts full = calibrateCoupled(c, domain, comm);
            out << "# fluid step: " << milliseconds(full.fluid) << "\n";
            out << "# DEM (" << subStepsFor(c) << " sub-steps, rotation and contact history "
                << "included): " << milliseconds(full.dem) << "\n";
            out << "# void fraction: " << milliseconds(full.void_fraction) << "\n";
            out << "# fluid forces (derivatives, sampling, force laws, exchange): "
                << milliseconds(full.forces) << "\n";
            const auto without = [&](auto&& change) {
                config::Case variant = c;
                change(variant);
                return calibrateCoupled(variant, domain, comm).forces;
            };
            if (c.coupling.pressure_gradient_force)
                out << "#   pressure gradient force: "
                    << marginal(full.forces, without([](config::Case& v) {
                                    v.coupling.pressure_gradient_force = false;
                                }))
                    << "\n";
            if (c.coupling.viscous_force)
                out << "#   viscous force: " << marginal(full.forces, without([](config::Case& v) {
                                                             v.coupling.viscous_force = false;
                                                         }))
                    << "\n";
            if (c.coupling.virtual_mass)
                out << "#   virtual mass: " << marginal(full.forces, without([](config::Case& v) {
                                                            v.coupling.virtual_mass = false;
                                                        }))
                    << "\n";
            out << "# whole step: " << milliseconds(full.total) << " ("
                << static_cast<long>(full.total * c.time.end / c.time.fluid_dt / 1e3)
                << " s of wall time for time.end = " << c.time.end << " s)\n";
        } else if (fluid) {
            const double step = calibrateFluid(c, domain, comm);
            out << "# fluid step: " << milliseconds(step) << " ("
                << static_cast<long>(step * c.time.end / c.time.fluid_dt / 1e3)
                << " s of wall time for time.end = " << c.time.end << " s)\n";
        } else {
            const double step = calibrateDem(c, domain, comm);
            char line[160];
            std::snprintf(line, sizeof(line),
                          "# DEM step (rotation and contact history included): %.3f ms (%ld s of "
                          "wall time for time.end = %g s)\n",
                          step, static_cast<long>(step * c.time.end / c.time.dem_dt / 1e3),
                          c.time.end);
            out << line;
        }
        log().setLevel(level);
    }
    for (const std::string& warning : warnings)
        out << "# warning: " << warning << "\n";
    return out.str();
}

} // namespace tubebed::app
