// The convection schemes on a swirl pulse carried up the tube: a solid-body rotation
// u = Ω(z) (−y, x, 0), Ω = Ω0 over 30 mm and 0 elsewhere, on a uniform axial flow U with a slip
// wall. The swirl is divergence-free and tangential at the wall, and so weak (Ω0 R = U/50) that
// its centrifugal pressure and secondary flow are of order (Ω0 R/U)² = 4e-4: the exact solution
// is Ω(z − U t), viscosity aside (√(ν t) = 0.8 mm over the run, half a layer). Checked:
//  - every scheme carries the pulse's centre of swirl, ∫ z Ω dV / ∫ Ω dV, at U. For a uniform
//    face flux the first moment of a conserved field moves at exactly U (upwind and linear faces
//    sum to the cells' values); only the secondary flow and the solver's tolerances perturb the
//    flux, so 0.1 of a layer is ample;
//  - the default `limited_linear` (OpenFOAM's limitedLinear 1 per component) has the smallest
//    L1 error of the three: `linear` oscillates at the pulse's steps, `upwind` smears them;
//  - its undershoot stays below 1 % of Ω0 (the limiter removes the central scheme's
//    oscillation; the implicit step's deferred correction leaves a little), where `linear`'s
//    passes 5 %, which shows the pulse is sharp enough to tell them apart.

#include "fluid_case.hpp"

#include <gtest/gtest.h>

using namespace tubebed;

namespace {

constexpr Real speed = 0.05, pulse_low = 0.02, pulse_high = 0.05;
constexpr Real radius = 0.0127;
constexpr Real spin = speed / 50 / radius; // Ω0, rad/s

struct PulseResult {
    Real highest = 0, lowest = 0; // of Ω over the cells, over Ω0
    Real centre = 0;              // ∫ z Ω dV / ∫ Ω dV, m
    Real l1 = 0;                  // ∫ |Ω − Ω_exact| dV over ∫ Ω_exact dV
};

PulseResult carry(fluid::ConvectionScheme scheme, int steps, Real dt) {
    fluid::FluidSettings settings = fluidcase::slipWallSettings(speed, dt);
    settings.convection = scheme;
    fluidcase::FluidCase c({.diameter = 2 * radius,
                            .length = 0.15,
                            .core_cells = 4,
                            .radial_cells = 4,
                            .axial_layers = 100},
                           settings);
    const auto local = static_cast<std::size_t>(c.local->numLocal());
    fields::VectorField u(local);
    for (std::size_t i = 0; i < local; ++i) {
        const Vec3& x = c.local->centre[i];
        const Real omega = x.z() > pulse_low && x.z() < pulse_high ? spin : 0.0;
        u[i] = Vec3(-omega * x.y(), omega * x.x(), speed);
    }
    c.solver->setVelocity(u);
    for (int s = 0; s < steps; ++s)
        c.solver->step();
    PulseResult r;
    r.highest = -1e300;
    r.lowest = 1e300;
    Real moment = 0, total = 0, misfit = 0, exact_total = 0;
    const Real shift = speed * steps * dt;
    for (std::size_t i = 0; i < c.owned(); ++i) {
        const Vec3& x = c.local->centre[i];
        const Vec3& v = c.solver->velocity()[i];
        const Real r2 = x.x() * x.x() + x.y() * x.y();
        const Real omega = (x.x() * v.y() - x.y() * v.x()) / r2;
        r.highest = std::max(r.highest, omega / spin);
        r.lowest = std::min(r.lowest, omega / spin);
        moment += x.z() * omega * c.local->volume[i];
        total += omega * c.local->volume[i];
        const Real z0 = x.z() - shift;
        const Real exact = z0 > pulse_low && z0 < pulse_high ? spin : 0.0;
        misfit += std::abs(omega - exact) * c.local->volume[i];
        exact_total += exact * c.local->volume[i];
    }
    r.centre = moment / total;
    r.l1 = misfit / exact_total;
    return r;
}

} // namespace

TEST(FluidConvection, TheLimitedSchemeCarriesASwirlPulseBestOfTheThree) {
    const Real dt = 0.015; // Courant U Δt/Δz = 0.5 on layers of 1.5 mm
    const int steps = 40;  // 0.6 s: the pulse moves 30 mm, its own length
    const PulseResult start = carry(fluid::ConvectionScheme::limited_linear, 0, dt);
    const Real expected_centre = start.centre + speed * steps * dt;
    const PulseResult limited = carry(fluid::ConvectionScheme::limited_linear, steps, dt);
    const PulseResult linear = carry(fluid::ConvectionScheme::linear, steps, dt);
    const PulseResult upwind = carry(fluid::ConvectionScheme::upwind, steps, dt);
    for (const auto& [name, r] : {std::pair{"limited_linear", limited}, std::pair{"linear", linear},
                                  std::pair{"upwind", upwind}}) {
        std::printf("%-15s swirl over its initial %+.5f .. %+.5f, centre %.6f m (exact %.6f), "
                    "L1 error %.4f\n",
                    name, r.lowest, r.highest, r.centre, expected_centre, r.l1);
        EXPECT_NEAR(r.centre, expected_centre, 0.1 * 1.5e-3) << name;
    }
    EXPECT_LT(limited.l1, linear.l1);
    EXPECT_LT(limited.l1, upwind.l1);
    EXPECT_GT(limited.lowest, -0.01);
    EXPECT_LT(linear.lowest, -0.05);
}
