// A fixed packed bed of alumina beads (species 1) in the 25.4 mm tube: the beads settle in still
// water through the coupled loop, are then frozen, and water flows through them at superficial
// velocities from 0.005 to 0.05 m/s. The pressure gradient in the bed's interior must match the
// Ergun equation with the interior's measured void fraction,
//   −dp/dz = 150 μ (1 − ε)² U / (ε³ d²) + 1.75 ρ (1 − ε) U² / (ε³ d),
// within 5 % (the issue's bound). The interior (the middle of the bed, 2.5 bandwidths clear of
// its ends, where the smoothed ε is flat along z) avoids the bed's ends, where the diffusion
// void fraction spreads the bed over a bandwidth. ε is the cross-section and axial mean over the
// interior cells of the ε the fluid solves with; Gidaspow's dense branch is Ergun's law written
// per particle (test_coupling_drag), so this checks the deposit, the sampling, the exchange and
// the fluid's porous-medium terms together. Moduli softened 1000×: only the packing matters.
// The fluid's wall slips, as in the porous-plug test of the fluid: Ergun's law (a wide bed) has no
// wall shear. Measured: +2.4 % at 0.005 m/s to +0.5 % at 0.05 m/s, and +3.5 % to +1.5 % for
// another packing of the same pour (ε 0.4927, drawn by rounding in the last bits), +3.7 % to
// +1.1 % for a third (ε 0.4970, after the fluid's divisions became products). With a
// no-slip wall the lowest velocity gave +4.8 % and, for a third packing, +5.07 %: the wall's
// shear is not the bed's law, and the bound would hang on the packing drawn.

#include "app/coupled_run.hpp"
#include "app/domain.hpp"
#include "config/case.hpp"
#include "parallel/communicator.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>

namespace tubebed {
namespace {

constexpr Real diameter = 0.006, mu = 1e-3, rho = 1000;

const char* case_text = R"(name: ergun
mesh:
  spec: {diameter: 0.0254, length: 0.4, core_cells: 4, radial_cells: 3, axial_layers: 80}
fluid: {density: 1000, viscosity: 1.0e-3, inlet_velocity: 0.0, slip_wall: true}
species:
  - {name: alumina, diameter: 0.006, density: 3690, youngs_modulus: 3.0e+8, poisson_ratio: 0.21,
     restitution: 0.5, friction: 0.5, count: 450}
time: {end: 1.0, fluid_dt: 1.0e-3, dem_dt: 1.25e-5}
dem: {insertion_solid_fraction: 0.45}
coupling: {two_way: true}
)";

struct Section {
    Real pressure_low = 0, pressure_high = 0, eps = 0;
};

// Cross-section means of p_rgh on two layers and the mean ε between them. Collective.
Section measure(const app::CoupledLoop& loop, const mesh::Mesh& mesh, int low, int high,
                const parallel::Communicator& comm) {
    const fields::LocalMesh& local = loop.localMesh();
    const fields::ScalarField p = loop.fluid().modifiedPressure();
    const auto& eps = loop.fluid().voidFractionOld();
    const auto per_layer = static_cast<std::size_t>(mesh.cellsPerLayer());
    double sums[6] = {0, 0, 0, 0, 0, 0}; // p·V and V on each layer, ε·V and V between
    for (std::size_t c = 0; c < static_cast<std::size_t>(local.numOwned()); ++c) {
        const auto layer =
            static_cast<int>(static_cast<std::size_t>(local.cell_global[c]) / per_layer);
        const Real v = local.volume[c];
        if (layer == low) {
            sums[0] += p[c] * v;
            sums[1] += v;
        }
        if (layer == high) {
            sums[2] += p[c] * v;
            sums[3] += v;
        }
        if (layer >= low && layer <= high) {
            sums[4] += eps[c] * v;
            sums[5] += v;
        }
    }
    comm.sumInPlace(std::span<double>(sums, 6));
    return {sums[0] / sums[1], sums[2] / sums[3], sums[4] / sums[5]};
}

TEST(CouplingErgun, FixedBedPressureDropIsErgun) {
    const parallel::Communicator world;
    const config::Case c = config::parseCase(case_text, "ergun.yaml");
    const app::Domain domain = app::buildDomain(c, world);
    particles::ParticleStore store;
    app::CoupledLoop loop(c, domain, world, store);
    // Settle in still water for 1 s (the beads fall from up to 0.33 m), then freeze the packing.
    while (loop.time() < 1.0 - 1e-9)
        loop.step();
    loop.freezeParticles(true);
    double top = 0;
    for (std::size_t i = 0; i < store.numOwned(); ++i)
        top = std::max(top, store.position[i].z() + store.radius[i]);
    top = world.max(top);
    const Real bandwidth = c.coupling.bandwidth * diameter;
    const auto& z = domain.mesh.layerZ();
    const Real dz = z[1] - z[0];
    const int low = static_cast<int>(std::ceil(2.5 * bandwidth / dz));
    const int high = static_cast<int>(std::floor((top - 2.5 * bandwidth) / dz)) - 1;
    ASSERT_GT(high - low, 3) << "bed too short for an interior section (top " << top << " m)";
    const Real length =
        0.5 * (z[static_cast<std::size_t>(high)] + z[static_cast<std::size_t>(high) + 1]) -
        0.5 * (z[static_cast<std::size_t>(low)] + z[static_cast<std::size_t>(low) + 1]);
    std::printf("packed bed: top %.4f m; interior layers %d-%d (%.4f m)\n", top, low, high, length);

    for (const Real velocity : {0.005, 0.01, 0.02, 0.035, 0.05}) {
        loop.setInletVelocity(velocity);
        Section mean;
        constexpr int settle_steps = 150, average_steps = 50;
        for (int s = 0; s < settle_steps + average_steps; ++s) {
            loop.step();
            if (s < settle_steps)
                continue;
            const Section now = measure(loop, domain.mesh, low, high, world);
            mean.pressure_low += now.pressure_low / average_steps;
            mean.pressure_high += now.pressure_high / average_steps;
            mean.eps += now.eps / average_steps;
        }
        const Real gradient = (mean.pressure_low - mean.pressure_high) / length;
        const Real e = mean.eps;
        const Real ergun =
            150 * mu * (1 - e) * (1 - e) * velocity / (e * e * e * diameter * diameter) +
            1.75 * rho * (1 - e) * velocity * velocity / (e * e * e * diameter);
        std::printf(
            "U = %.3f m/s: interior eps %.4f, -dp/dz = %.1f Pa/m, Ergun %.1f Pa/m (%+.2f %%)\n",
            velocity, e, gradient, ergun, 100 * (gradient / ergun - 1));
        EXPECT_NEAR(gradient, ergun, 0.05 * ergun) << "U = " << velocity;
    }
}

} // namespace
} // namespace tubebed
