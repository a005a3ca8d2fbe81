// Validation 3: a static porous plug (ε = 0.45 over 0.05 m, K from the Ergun law with the
// grain diameter d, u_p = 0) with a slip wall, so that the flow stays a plug: the pressure drop
// must be the 1-D Ergun value across Ū = 0.005–0.05 m/s. The plug's edges are smooth (tanh
// ramps of 2.5 mm, as a smoothed CFD-DEM void fraction is): at a sharp jump of the drag the
// collocated cell gradient cannot balance the drag in the edge cells, which costs about half a
// cell of pressure drop at each edge (logged below for the sharp plug; first order in dz).
#include "fluid_case.hpp"

#include <gtest/gtest.h>

using namespace tubebed;

namespace {

constexpr Real plug_eps = 0.45;
constexpr Real grain = 2e-3; // m
constexpr Real plug_start = 0.05, plug_end = 0.10;
constexpr Real edge_width = 2.5e-3; // m
constexpr Real mu = 1e-3, rho = 1000.0;
constexpr Real length = 0.15;

Real plugEps(Real z, bool sharp) {
    if (sharp)
        return z > plug_start && z < plug_end ? plug_eps : 1.0;
    const Real inside =
        0.5 * (std::tanh((z - plug_start) / edge_width) - std::tanh((z - plug_end) / edge_width));
    return 1.0 - (1.0 - plug_eps) * inside;
}

// Ergun's −dp/dz for a superficial velocity through a bed of void fraction eps.
Real ergunGradient(Real eps, Real superficial) {
    const Real solid = 1.0 - eps;
    const Real e3 = eps * eps * eps;
    return 150.0 * mu * solid * solid * superficial / (e3 * grain * grain) +
           1.75 * rho * solid * superficial * superficial / (e3 * grain);
}

// The drag coefficient that gives Ergun's gradient in model A: −ε dp/dz = K u, u = Ū/ε.
Real ergunK(Real eps, Real superficial) {
    return eps * eps * ergunGradient(eps, superficial) / superficial;
}

// ∫ Ergun dz over the profile (Simpson, 20 000 intervals: exact to far below 1e-6).
Real ergunDrop(Real superficial, bool sharp) {
    if (sharp)
        return ergunGradient(plug_eps, superficial) * (plug_end - plug_start);
    const int n = 20000;
    const Real h = length / n;
    Real sum = 0.0;
    for (int i = 0; i <= n; ++i) {
        const Real weight = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        sum += weight * ergunGradient(plugEps(i * h, false), superficial);
    }
    return sum * h / 3.0;
}

struct PlugRun {
    Real drop = 0.0;
    fluid::StepReport report;
};

PlugRun runPlug(Real superficial, bool slip, bool sharp) {
    mesh::OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = length;
    spec.core_cells = 4;
    spec.radial_cells = 4;
    spec.axial_layers = 120; // 1.25 mm: two cells per edge width, the sharp plug on faces
    fluid::FluidSettings settings;
    settings.density = rho;
    settings.viscosity = mu;
    settings.inlet_velocity = superficial;
    settings.slip_wall = slip;
    settings.dt = 0.01;
    settings.pressure_absolute_tolerance = 1e-12;
    settings.pressure_relative_tolerance = 0.0;
    settings.momentum_absolute_tolerance = 1e-12;
    fluidcase::FluidCase c(spec, settings);
    fields::ScalarField eps(static_cast<std::size_t>(c.local->numLocal()), 1.0);
    fields::VectorField u(eps.size());
    for (std::size_t i = 0; i < c.owned(); ++i) {
        eps[i] = plugEps(c.local->centre[i].z(), sharp);
        c.solver->dragCoefficient()[i] = ergunK(eps[i], superficial);
        u[i] = Vec3(0, 0, superficial / eps[i]);
    }
    c.solver->voidFraction() = eps;
    c.solver->setInitialVoidFraction(eps);
    c.solver->setVelocity(u);
    PlugRun run;
    for (int s = 0; s < 40; ++s)
        run.report = c.solver->step();
    run.drop = run.report.inlet_pressure; // the outlet is at 0; no drop outside the plug
    return run;
}

} // namespace

TEST(FluidPorous, ErgunPlugSlipWall) {
    for (Real superficial : {0.005, 0.02, 0.05}) {
        const PlugRun run = runPlug(superficial, true, false);
        const Real expected = ergunDrop(superficial, false);
        logInfo() << "porous plug, slip wall, U " << superficial << " m/s: dp " << run.drop
                  << " Pa, Ergun " << expected << " Pa, ratio " << run.drop / expected
                  << ", mass imbalance " << run.report.mass_imbalance;
        // Issue tolerance: within 1 % of the 1-D Ergun value.
        EXPECT_NEAR(run.drop / expected, 1.0, 0.01) << "U = " << superficial;
    }
}

TEST(FluidPorous, SharpPlugAndNoSlipWall) {
    const Real superficial = 0.02;
    const Real smooth = runPlug(superficial, true, false).drop;
    const Real no_slip = runPlug(superficial, false, false).drop;
    const Real sharp = runPlug(superficial, true, true).drop;
    const Real expected = ergunDrop(superficial, false);
    logInfo() << "porous plug, U " << superficial << " m/s: slip " << smooth << " Pa, no-slip "
              << no_slip << " Pa (+" << 100.0 * (no_slip - smooth) / expected
              << " % of Ergun); sharp edges, slip: " << sharp
              << " Pa = " << sharp / ergunDrop(superficial, true) << " of Ergun";
    // Wall friction (a Brinkman layer in the plug, developing flow outside) only adds drag.
    EXPECT_GT(no_slip, smooth);
    // The sharp plug loses at most about half a cell of drop per edge (the header's estimate:
    // 0.625 mm of the 50 mm plug at each of its two edges).
    EXPECT_NEAR(sharp / ergunDrop(superficial, true), 1.0, 2 * 0.625 / 50.0);
}
