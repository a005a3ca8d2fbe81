// A small mono-disperse bed (100 alumina beads) fluidized by water in the 25.4 mm tube at the
// paper's second flow rate, through the coupled loop with two-way coupling: once the bed floats,
// the modified-pressure drop from the inlet to the outlet carries the bed's buoyant weight,
// Δp_rgh = Σ (m − ρ_f V_p) g / A, averaged over time (the incompressible fluid's pressure answers
// every ∂ε/∂t of the colliding beads at once, so the instantaneous drop swings by ±2 kPa). What
// the fluid does not carry rests on the distributor: the beads touching it are counted and
// reported (1–2 on average, at most 1 % of the weight each; at 0.137 m/s the drop came out
// 2.5 % low, mostly for that reason, friction 0 or 0.5 alike). Moduli are softened 1000× so that a
// 12.5 µs DEM step resolves the contacts (the step check confirms it) and the test stays short;
// the weight balance does not depend on the contact stiffness.

#include "app/coupled_run.hpp"
#include "app/domain.hpp"
#include "config/case.hpp"
#include "core/timer.hpp"
#include "coupling/drag.hpp"
#include "parallel/communicator.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>

namespace tubebed {
namespace {

constexpr int bead_count = 100;
constexpr Real diameter = 0.006, density = 3690;

const char* case_text = R"(name: fluidized
mesh:
  spec: {diameter: 0.0254, length: 0.2, core_cells: 4, radial_cells: 3, axial_layers: 40}
fluid: {density: 1000, viscosity: 1.0e-3, inlet_velocity: 0.164}
species:
  - {name: alumina, diameter: 0.006, density: 3690, youngs_modulus: 3.0e+8, poisson_ratio: 0.21,
     restitution: 0.5, friction: 0.5, count: 100}
time: {end: 3.0, fluid_dt: 1.0e-3, dem_dt: 1.25e-5}
coupling: {two_way: true}
)";

TEST(CouplingFluidized, PressureDropCarriesTheBuoyantWeight) {
    const parallel::Communicator world;
    const config::Case c = config::parseCase(case_text, "fluidized.yaml");
    const app::Domain domain = app::buildDomain(c, world);
    particles::ParticleStore store;
    app::CoupledLoop loop(c, domain, world, store);

    // The section of the mesh's wall polygon (what the inflow passes through).
    Real volume_sum = 0;
    for (const Real v : domain.mesh.cellVolumes())
        volume_sum += v;
    const Real area = volume_sum / (domain.mesh.layerZ().back() - domain.mesh.layerZ().front());
    const Real volume = coupling::particleVolume(diameter);
    const Real weight = bead_count * (density - 1000) * volume * 9.81 / area;

    const Real t_end = 3.0, t_average = 0.5;
    const auto steps = std::lround(t_end / loop.fluidTimeStep());
    Real sum = 0, height = 0, max_imbalance = 0, on_bottom = 0;
    long samples = 0;
    for (long s = 1; s <= steps; ++s) {
        const app::CouplingStepReport report = loop.step();
        max_imbalance = std::max(max_imbalance, report.balance.relative_imbalance);
        if (report.time > t_average + 1e-9) {
            sum += report.fluid.inlet_pressure;
            height += report.mean_particle_height;
            for (std::size_t i = 0; i < store.numOwned(); ++i)
                on_bottom += store.position[i].z() < store.radius[i] ? 1.0 : 0.0;
            ++samples;
        }
        if (s % 250 == 0)
            std::printf("t = %.3f s: inlet p_rgh %.1f Pa (buoyant weight / area %.1f Pa), mean "
                        "height %.4f m, mean v_z %.4f m/s\n",
                        report.time, report.fluid.inlet_pressure, weight,
                        report.mean_particle_height, report.mean_particle_velocity.z());
    }
    std::printf("%s", timers().summary(0.0).c_str());
    const Real drop = sum / static_cast<Real>(samples);
    std::printf("fluidized bed of %d alumina beads at U = 0.164 m/s: mean Delta p_rgh over "
                "%.2f-%.2f s = %.2f Pa, buoyant weight / area = %.2f Pa (%+.2f %%), mean bead "
                "height %.4f m, beads touching the distributor %.2f on average, max momentum "
                "imbalance %.2e\n",
                bead_count, t_average, t_end, drop, weight, 100 * (drop / weight - 1),
                height / static_cast<Real>(samples),
                world.sum(on_bottom) / static_cast<Real>(samples), max_imbalance);
    // The issue's bound; wall shear and the bed's residual acceleration stay well inside it.
    EXPECT_NEAR(drop, weight, 0.02 * weight);
    // Deposit and sample are transposes: the exchange balances to round-off.
    EXPECT_LT(max_imbalance, 1e-10);
}

} // namespace
} // namespace tubebed
