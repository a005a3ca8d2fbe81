// Validation 1: laminar pipe flow at Re_D = 100 against Hagen–Poiseuille, on three O-grids.
#include "fluid_case.hpp"

#include <gtest/gtest.h>

using namespace tubebed;

namespace {

struct PoiseuilleResult {
    Real profile_error = 0.0;  // relative L2 on the reference section
    Real gradient_ratio = 0.0; // −dp/dz over 32 μ Ū / D²
    Real last_change = 0.0;    // relative change of the gradient over the last step
};

constexpr Real diameter = 0.0254;
constexpr Real density = 1000.0;
constexpr Real viscosity = 0.1; // Pa s: ν = 1e-4 m²/s, so that Re_D = 100 develops in seconds
constexpr Real reynolds = 100.0;

PoiseuilleResult runPoiseuille(int core_cells, int steps) {
    const Real nu = viscosity / density;
    const Real mean_velocity = reynolds * nu / diameter;
    const Real radius = 0.5 * diameter;
    mesh::OGridSpec spec;
    // The wall polygon gets the circle's area, so that the flow rate Ū πR² is the circle's.
    spec.diameter = fluidcase::equalAreaDiameter(diameter, core_cells);
    spec.length = 0.1;
    spec.core_cells = core_cells;
    spec.radial_cells = core_cells;
    spec.axial_layers = 10;
    fluid::FluidSettings settings;
    settings.density = density;
    settings.viscosity = viscosity;
    settings.inlet_velocity = mean_velocity;
    settings.inlet_profile = fluid::InletProfile::parabolic;
    settings.dt = 0.01;
    settings.pressure_absolute_tolerance = 1e-10;
    settings.pressure_relative_tolerance = 0.0;
    settings.momentum_absolute_tolerance = 1e-10;
    fluidcase::FluidCase c(spec, settings);
    const auto exact = [&](const Vec3& x) {
        const Real r2 = (x.x() * x.x() + x.y() * x.y()) / (radius * radius);
        return 2.0 * mean_velocity * (1.0 - r2);
    };
    fields::VectorField u(static_cast<std::size_t>(c.local->numLocal()));
    for (std::size_t i = 0; i < u.size(); ++i)
        u[i] = Vec3(0, 0, std::max(0.0, exact(c.local->centre[i])));
    c.solver->setVelocity(u);

    const int first = 4, last = 6; // sections well away from the inlet and the outlet
    const Real dz = spec.length / spec.axial_layers;
    const Real expected = 32.0 * viscosity * mean_velocity / (diameter * diameter);
    PoiseuilleResult result;
    Real previous = 0.0;
    for (int s = 0; s < steps; ++s) {
        c.solver->step();
        const fields::ScalarField p = c.solver->modifiedPressure();
        const Real gradient =
            (fluidcase::layerMean(c, p, first) - fluidcase::layerMean(c, p, last)) /
            ((last - first) * dz);
        result.gradient_ratio = gradient / expected;
        result.last_change = std::abs(gradient - previous) / expected;
        previous = gradient;
    }
    const int reference_layer = 5;
    double sums[2] = {0, 0};
    for (std::size_t i = 0; i < c.owned(); ++i)
        if (c.mesh->layerOf(c.local->cell_global[i]) == reference_layer) {
            const Real ue = exact(c.local->centre[i]);
            const Real e = c.solver->velocity()[i].z() - ue;
            sums[0] += c.local->volume[i] * e * e;
            sums[1] += c.local->volume[i] * ue * ue;
        }
    c.local->comm().sumInPlace(std::span<double>(sums, 2));
    result.profile_error = std::sqrt(sums[0] / sums[1]);
    return result;
}

} // namespace

TEST(FluidPoiseuille, ProfileGradientAndOrder) {
    const int meshes[3] = {4, 6, 8};
    PoiseuilleResult results[3];
    for (int m = 0; m < 3; ++m) {
        results[m] = runPoiseuille(meshes[m], 150);
        logInfo() << "poiseuille core_cells " << meshes[m] << ": profile L2 error "
                  << results[m].profile_error << ", dp/dz / (32 mu U / D^2) "
                  << results[m].gradient_ratio << ", last change " << results[m].last_change;
        // The run must have reached its steady state for the comparison to mean anything.
        EXPECT_LT(results[m].last_change, 1e-5);
    }
    const Real order_fine =
        std::log(results[1].profile_error / results[2].profile_error) / std::log(8.0 / 6.0);
    const Real order_coarse =
        std::log(results[0].profile_error / results[1].profile_error) / std::log(6.0 / 4.0);
    const Real order =
        std::log(results[0].profile_error / results[2].profile_error) / std::log(2.0);
    logInfo() << "poiseuille profile error order: " << order_coarse << " (4->6), " << order_fine
              << " (6->8), " << order << " (4->8)";
    // Issue tolerances: 1 % on the profile and the gradient on the finest (reference) mesh.
    EXPECT_LT(results[2].profile_error, 0.01);
    EXPECT_NEAR(results[2].gradient_ratio, 1.0, 0.01);
    // Second-order scheme: the error must fall at least at order 1.8 over the three meshes.
    EXPECT_GE(order, 1.8);
}
