// A single sphere settling from rest in still water, through the coupled loop: with one-way
// coupling its terminal velocity must be the one its own drag law gives at ε = 1
// (coupling::terminalVelocity) and its first acceleration (ρ_p − ρ_f) g / (ρ_p + C_vm ρ_f)
// (buoyancy once, added mass in the integrator); with two-way coupling the sphere drags the
// fluid it samples along, and its terminal velocity is reported against the one-way value.
// The tube is wide (D/d ≥ 10) so the wall plays little part.

#include "app/coupled_run.hpp"
#include "app/domain.hpp"
#include "app/simulation.hpp"
#include "config/case.hpp"
#include "core/error.hpp"
#include "coupling/drag.hpp"
#include "coupling/forces.hpp"
#include "dem/dem_system.hpp"
#include "parallel/communicator.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>

namespace tubebed {
namespace {

struct Bead {
    const char* name;
    Real diameter;
    Real density;
    Real youngs_modulus;
    Real poisson_ratio;
};
// The two species of the paper.
constexpr Bead alumina{"alumina", 0.006, 3690, 300e9, 0.21};
constexpr Bead aluminum{"aluminum", 0.0048, 2760, 71e9, 0.34};

struct MeshChoice {
    int core_cells, radial_cells, axial_layers;
    Real length;
};

// The fluid and coupling settings a test may change; the defaults are water and the paper's.
struct Options {
    Real viscosity = 1.0e-3;
    Real fluid_dt = 5.0e-4;
    const char* coupling = ""; // extra keys of the coupling map, e.g. "drag_treatment: ..."
};

std::string caseText(const Bead& bead, bool two_way, const MeshChoice& m, Real t_end,
                     const Options& o = {}) {
    char text[2048];
    std::snprintf(text, sizeof(text),
                  "name: settling\n"
                  "mesh:\n  spec: {diameter: 0.064, length: %g, core_cells: %d, radial_cells: %d, "
                  "axial_layers: %d}\n"
                  "fluid: {density: 1000, viscosity: %g, inlet_velocity: 0}\n"
                  "species:\n  - {name: %s, diameter: %g, density: %g, youngs_modulus: %g, "
                  "poisson_ratio: %g, count: 0}\n"
                  "time: {end: %g, fluid_dt: %g, dem_dt: 1.0e-4}\n"
                  // A lone sphere never touches anything: the Hertz step limit does not apply.
                  "dem: {accept_long_time_step: true}\n"
                  "coupling: {two_way: %s%s%s}\n",
                  m.length, m.core_cells, m.radial_cells, m.axial_layers, o.viscosity, bead.name,
                  bead.diameter, bead.density, bead.youngs_modulus, bead.poisson_ratio, t_end,
                  o.fluid_dt, two_way ? "true" : "false", *o.coupling != 0 ? ", " : "", o.coupling);
    return text;
}

struct Settling {
    Real first_acceleration = 0; // −v_z after the first fluid step / Δt_f
    Real final_velocity = 0;     // −v_z at the end
    Real velocity_before = 0;    // −v_z 0.05 s before the end
    Real max_momentum_imbalance = 0;
    Real max_mass_imbalance = 0;
};

Settling settle(const Bead& bead, bool two_way, const MeshChoice& m, Real t_end, Real z0,
                const Options& options = {}) {
    const parallel::Communicator world;
    const config::Case c =
        config::parseCase(caseText(bead, two_way, m, t_end, options), "settling.yaml");
    const app::Domain domain = app::buildDomain(c, world);
    particles::ParticleStore store;
    if (world.rank() == 0) {
        const dem::DemSettings settings = app::demSettingsFor(c, 0.032, m.length);
        dem::DemSystem::addParticles(store, settings, {{1, bead.diameter / 2, Vec3(0, 0, z0)}}, 0);
    }
    app::CoupledLoop loop(c, domain, world, store);
    Settling result;
    const auto steps = std::lround(t_end / loop.fluidTimeStep());
    const auto before = steps - std::lround(0.05 / loop.fluidTimeStep());
    for (long s = 1; s <= steps; ++s) {
        const app::CouplingStepReport report = loop.step();
        const Real v = -report.mean_particle_velocity.z();
        if (s == 1)
            result.first_acceleration = v / loop.fluidTimeStep();
        if (s == before)
            result.velocity_before = v;
        result.final_velocity = v;
        result.max_momentum_imbalance =
            std::max(result.max_momentum_imbalance, report.balance.relative_imbalance);
        result.max_mass_imbalance =
            std::max(result.max_mass_imbalance, std::abs(report.fluid.max_cell_mass_imbalance));
    }
    return result;
}

Real terminal(const Bead& bead, Real viscosity = 1e-3) {
    return coupling::terminalVelocity(coupling::makeDragLaw({}), bead.diameter, bead.density, 1000,
                                      viscosity, 9.81, 1.0);
}

Real addedMassAcceleration(const Bead& bead) {
    return (bead.density - 1000) * 9.81 / (bead.density + 0.5 * 1000);
}

// The case's wall materials reach the DEM: the tube's own, the others the particle's (unset).
TEST(CouplingSettling, CaseWallMaterialsReachTheDem) {
    const MeshChoice m{4, 4, 10, 0.1};
    const config::Case c = config::parseCase(
        caseText(alumina, false, m, 0.01), "walls.yaml",
        {"walls.tube={youngs_modulus: 6.3e+10, poisson_ratio: 0.22, restitution: 0.9, "
         "friction: 0.2}"});
    const dem::DemSettings settings = app::demSettingsFor(c, 0.032, m.length);
    ASSERT_TRUE(settings.walls.tube.has_value());
    EXPECT_EQ(settings.walls.tube->youngs_modulus, 6.3e10);
    EXPECT_EQ(settings.walls.tube->poisson_ratio, 0.22);
    EXPECT_EQ(settings.walls.tube->restitution, 0.9);
    EXPECT_EQ(settings.walls.tube->friction, 0.2);
    EXPECT_FALSE(settings.walls.bottom.has_value() || settings.walls.top.has_value());
}

TEST(CouplingSettling, OneWayTerminalVelocityAndAddedMass) {
    // One-way: the fluid stays at rest, so a coarse mesh is enough.
    const MeshChoice coarse{2, 2, 20, 0.8};
    for (const Bead& bead : {alumina, aluminum}) {
        const Settling s = settle(bead, false, coarse, 0.8, 0.75);
        const Real vt = terminal(bead), a0 = addedMassAcceleration(bead);
        std::printf("%s one-way: v_t %.5f m/s (drag law %.5f, %+.3f %%), first acceleration %.4f "
                    "m/s^2 ((rho_p - rho_f) g / (rho_p + C rho_f) = %.4f, %+.3f %%)\n",
                    bead.name, s.final_velocity, vt, 100 * (s.final_velocity / vt - 1),
                    s.first_acceleration, a0, 100 * (s.first_acceleration / a0 - 1));
        // The bound; the held-force ODE converges to the drag law's fixed point.
        EXPECT_NEAR(s.final_velocity, vt, 0.01 * vt) << bead.name;
        // Settled: the last 0.05 s changed the velocity by under 0.1 % of it.
        EXPECT_NEAR(s.final_velocity, s.velocity_before, 1e-3 * vt) << bead.name;
        // The bound; without added mass it would be 7-10 % higher, buoyancy twice 40 %.
        EXPECT_NEAR(s.first_acceleration, a0, 0.02 * a0) << bead.name;
    }
}

TEST(CouplingSettling, TwoWayTerminalVelocity) {
    const MeshChoice mesh{4, 4, 100, 0.6};
    const Real vt_one_way = terminal(alumina);
    const Settling s = settle(alumina, true, mesh, 0.5, 0.55);
    const Real tube = 0.064, d = alumina.diameter;
    // Wall factor of a sphere in a tube at high Re (Di Felice 1996 / Munroe: 1 − (d/D)^1.5).
    const Real wall_corrected = vt_one_way * (1 - std::pow(d / tube, 1.5));
    std::printf("alumina two-way: v_t %.5f m/s (%+.2f %% of one-way %.5f; paper 0.671; "
                "wall-corrected one-way %.5f), first acceleration %.4f m/s^2, max momentum "
                "imbalance %.2e, max cell mass imbalance %.2e\n",
                s.final_velocity, 100 * (s.final_velocity / vt_one_way - 1), vt_one_way,
                wall_corrected, s.first_acceleration, s.max_momentum_imbalance,
                s.max_mass_imbalance);
    // The goal for the self-induced velocity: within 10 % of the one-way value.
    EXPECT_NEAR(s.final_velocity, vt_one_way, 0.10 * vt_one_way);
    // Deposit and sample are transposes: the exchange balances to round-off.
    EXPECT_LT(s.max_momentum_imbalance, 1e-10);
    // Continuity with the bead moving through the cells (∂ε/∂t of its deposit): every cell to
    // 1e-10, the fluid tests' bound for a tightly solved pressure (measured 4e-13).
    EXPECT_LT(s.max_mass_imbalance, 1e-10);
}

// A 0.5 mm bead in a liquid 100 times as viscous as water: Stokes response time
// m (1 + C ρ_f/ρ_p) / (3π μ d) = 0.45 ms, so a fluid step of 2 ms is 4.4 response times.
constexpr Bead fine_bead{"fine", 0.0005, 2760, 71e9, 0.34};
constexpr Real syrup = 0.1;

TEST(CouplingSettling, ExplicitDragStopsPastItsLimitSemiImplicitSettles) {
    const MeshChoice coarse{2, 2, 20, 0.8};
    const Real vt = terminal(fine_bead, syrup);
    // Held over 2 ms the explicit drag overshoots (|1 − β Δt_f/m| = 3.4): the run must stop
    // before the first sub-step, naming the criterion.
    try {
        settle(fine_bead, false, coarse, 0.01, 0.75, {syrup, 2e-3, "drag_treatment: explicit"});
        ADD_FAILURE() << "the explicit drag at 4.4 response times per step did not stop";
    } catch (const Fault& fault) {
        EXPECT_NE(std::string(fault.what()).find("explicit drag unstable"), std::string::npos)
            << fault.what();
    }
    // Semi-implicit, the same step reaches the drag law's terminal velocity: at steady state the
    // implicit update's fixed point is β v = (ρ_p − ρ_f) V_p g exactly, so 0.1 % is round-off
    // plus the residual decay after 50 steps of the 4.4-fold step.
    const Settling semi =
        settle(fine_bead, false, coarse, 0.1, 0.75, {syrup, 2e-3, "drag_treatment: semi_implicit"});
    std::printf("fine bead semi-implicit at 4.4 response times per step: v_t %.6f m/s (drag law "
                "%.6f, %+.4f %%)\n",
                semi.final_velocity, vt, 100 * (semi.final_velocity / vt - 1));
    EXPECT_NEAR(semi.final_velocity, vt, 1e-3 * vt);
    // Explicit under its limit (0.44 response times per step) settles to the same value.
    const Settling below = settle(fine_bead, false, coarse, 0.1, 0.75, {syrup, 2e-4, ""});
    EXPECT_NEAR(below.final_velocity, vt, 1e-3 * vt);
}

TEST(CouplingSettling, ExplicitAddedMassStopsWhenItOutweighsTheParticle) {
    const MeshChoice coarse{2, 2, 20, 0.8};
    // A bead of 400 kg/m³ rising in water: its added mass 0.5 ρ_f V_p is 1.25 times its own, so
    // the lagged (explicit) added mass feeds back more than it damps.
    const Bead light{"light", 0.006, 400, 1e9, 0.3};
    try {
        settle(light, false, coarse, 0.01, 0.3, {1e-3, 5e-4, "virtual_mass_treatment: explicit"});
        ADD_FAILURE() << "the explicit added mass at m_a/m = 1.25 did not stop";
    } catch (const Fault& fault) {
        EXPECT_NE(std::string(fault.what()).find("explicit virtual mass unstable"),
                  std::string::npos)
            << fault.what();
    }
    // Implicit, the same bead rises with (ρ_f − ρ_p) g / (ρ_p + C ρ_f) at first.
    const Settling rising = settle(light, false, coarse, 0.01, 0.3, {});
    const Real a0 = (1000.0 - light.density) * 9.81 / (light.density + 0.5 * 1000);
    EXPECT_NEAR(-rising.first_acceleration, a0, 0.02 * a0);
}

// Counts the data rows of run_dir/coupling.csv.
long monitorRows(const std::string& run_dir) {
    std::ifstream in(std::filesystem::path(run_dir) / "coupling.csv");
    std::string line;
    long rows = -1; // the header
    while (std::getline(in, line))
        ++rows;
    return rows;
}

TEST(CouplingSettling, RunCoupledAndRunFluidWriteOneMonitorRowPerStep) {
    const parallel::Communicator world;
    const MeshChoice coarse{2, 2, 20, 0.8};
    const config::Case c = config::parseCase(caseText(alumina, true, coarse, 0.01), "run.yaml");
    const app::Domain domain = app::buildDomain(c, world);
    const std::string run_dir =
        (std::filesystem::path(TUBEBED_BINARY_DIR) / "coupling_run_monitor").string();
    std::filesystem::create_directories(run_dir);
    particles::ParticleStore store;
    if (world.rank() == 0) {
        const dem::DemSettings settings = app::demSettingsFor(c, 0.032, coarse.length);
        dem::DemSystem::addParticles(store, settings, {{1, alumina.diameter / 2, Vec3(0, 0, 0.5)}},
                                     0);
    }
    app::runCoupled(c, domain, world, store, run_dir);
    // 0.01 s of 5e-4 s steps.
    EXPECT_EQ(monitorRows(run_dir), 20);
    if (store.numOwned() > 0) {
        EXPECT_LT(store.position[0].z(), 0.5); // it fell
    }
    app::runFluid(c, domain, world, run_dir);
    EXPECT_EQ(monitorRows(run_dir), 20);
}

} // namespace
} // namespace tubebed
