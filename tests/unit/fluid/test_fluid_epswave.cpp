// Validation 4: a prescribed void-fraction wave ε(z − ct) between 0.5 and 1 moving up the
// tube, slip wall: discrete continuity and the exact 1-D velocity u = c + (Ū − c)/ε.
#include "fluid_case.hpp"

#include <gtest/gtest.h>

using namespace tubebed;

namespace {
constexpr Real wave_speed = 0.02;  // c, m/s
constexpr Real superficial = 0.05; // Ū, m/s
constexpr Real wave_centre = 0.06; // m, at t = 0
constexpr Real wave_width = 0.015; // m
Real waveEps(Real z, Real t) {
    const Real s = (z - wave_centre - wave_speed * t) / wave_width;
    return 1.0 - 0.5 * std::exp(-s * s);
}
} // namespace

TEST(FluidEpsWave, ContinuityAndExactVelocity) {
    mesh::OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = 0.15;
    spec.core_cells = 4;
    spec.radial_cells = 4;
    spec.axial_layers = 100;
    const fluid::FluidSettings settings = fluidcase::slipWallSettings(superficial, 5e-3);
    fluidcase::FluidCase c(spec, settings);
    const std::size_t local = static_cast<std::size_t>(c.local->numLocal());
    fields::ScalarField eps(local, 1.0);
    fields::VectorField u(local);
    for (std::size_t i = 0; i < local; ++i) {
        eps[i] = waveEps(c.local->centre[i].z(), 0.0);
        u[i] = Vec3(0, 0, wave_speed + (superficial - wave_speed) / eps[i]);
    }
    c.solver->setInitialVoidFraction(eps);
    c.solver->setVelocity(u);
    Real worst_mass = 0.0, worst_cell_mass = 0.0;
    const int steps = 100;
    for (int s = 1; s <= steps; ++s) {
        const Real t = s * settings.dt;
        for (std::size_t i = 0; i < c.owned(); ++i)
            c.solver->voidFraction()[i] = waveEps(c.local->centre[i].z(), t);
        const fluid::StepReport report = c.solver->step();
        worst_mass = std::max(worst_mass, std::abs(report.mass_imbalance));
        worst_cell_mass = std::max(worst_cell_mass, report.max_cell_mass_imbalance);
    }
    const Real t = steps * settings.dt;
    Real worst_error = 0.0, worst_lateral = 0.0;
    for (std::size_t i = 0; i < c.owned(); ++i) {
        const Real e = waveEps(c.local->centre[i].z(), t);
        const Real exact = wave_speed + (superficial - wave_speed) / e;
        const Vec3& v = c.solver->velocity()[i];
        worst_error = std::max(worst_error, std::abs(v.z() - exact) / exact);
        worst_lateral = std::max(worst_lateral, std::hypot(v.x(), v.y()) / exact);
    }
    worst_error = c.local->comm().max(worst_error);
    worst_lateral = c.local->comm().max(worst_lateral);
    logInfo() << "epswave: max |u_z − u_exact|/u_exact " << worst_error << ", lateral "
              << worst_lateral << ", mass imbalance (global) " << worst_mass << ", per cell "
              << worst_cell_mass;
    // Issue tolerances: continuity to 1e-10 of the through-flow with the pressure solved to
    // 1e-12; the velocity within 0.5 % of the exact 1-D solution.
    EXPECT_LE(worst_mass, 1e-10);
    EXPECT_LE(worst_cell_mass, 1e-10);
    EXPECT_LE(worst_error, 0.005);
    EXPECT_LE(worst_lateral, 0.005);
}
