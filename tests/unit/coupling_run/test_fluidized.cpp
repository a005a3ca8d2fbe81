// Mono-disperse beds (250 beads of one species) fluidized by water in the 25.4 mm tube at the
// paper's two flow rates, through the coupled loop with two-way coupling (issue: fluidization).
// 1. Once the bed floats, the modified-pressure drop from the inlet to the outlet carries the
//    bed's buoyant weight, Δp_rgh = Σ (m − ρ_f V_p) g / A, time-averaged; within 2 %. What the
//    fluid does not carry rests on the distributor (the beads touching it are counted and
//    reported) or on the wall by friction.
// 2. The expanded voidage, from the bed height h = 2 × the mean bead height (a uniform bed from
//    0 to h), agrees within 10 % (the issue's bound; Richardson–Zaki itself scatters by ±5–10 %
//    in ε for D/d ≈ 4–5) with Richardson–Zaki, U = v_i ε^n with n = 2.4 (the paper's) and the
//    wall-corrected v_i = v_t 10^(−d/D), v_t the terminal velocity of the code's drag law with
//    the Newton cap (C_d = 0.44 above Re = 1000, the single-sphere value in this regime). The
//    uncapped law that the runs use (as CFDEM) puts v_t at 0.925 and 0.601 m/s, 38 % and 27 %
//    above the paper's measured 0.671 and 0.473 m/s, and with that v_t the reference misses by
//    9–19 %; the bed never sees that C_d (its drag is Gidaspow's Ergun branch, ε < 0.8), so it
//    is the reference, not the bed, that is off. The uncapped v_t, the paper's v_t and the
//    reference without the wall correction are printed alongside, and Garside & Al-Dibouni's
//    voidage (n from Re_t, Munroe's wall factor), which is lower than the reference here (the
//    uncorrected value lower still, so the two do not bracket it as expected): the bed's
//    voidage is reported against both.
// 3. The same voidage against Gidaspow's law in a homogeneous bed (the balance
//    postproc/equilibrium.py solves), in closed form per branch from docs/models.md 2.2 (the
//    code's law must balance there too): the coupled loop must reproduce what its drag law
//    predicts, within 10 % (measured −0.5 to −4.9 %; the aluminum bed at 0.164 m/s sits at the
//    law's switch, ε = 0.8, where its jump straddles the weight).
// Moduli are softened 1000× so that a 12.5 µs DEM step resolves the contacts (the step check
// confirms it) and the test stays short; neither balance depends on the contact stiffness.

#include "app/coupled_run.hpp"
#include "app/domain.hpp"
#include "config/case.hpp"
#include "core/timer.hpp"
#include "coupling/drag.hpp"
#include "coupling/forces.hpp"
#include "parallel/communicator.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>

namespace tubebed {
namespace {

constexpr int bead_count = 250;

struct Bed {
    const char* species;
    Real diameter, density, youngs_modulus, poisson_ratio, velocity;
};

std::string caseText(const Bed& bed) {
    char text[1024];
    std::snprintf(text, sizeof(text), R"(name: fluidized
mesh:
  spec: {diameter: 0.0254, length: 0.36, core_cells: 4, radial_cells: 3, axial_layers: 72}
fluid: {density: 1000, viscosity: 1.0e-3, inlet_velocity: %.6g}
species:
  - {name: %s, diameter: %.6g, density: %.6g, youngs_modulus: %.6g, poisson_ratio: %.6g,
     restitution: 0.5, friction: 0.5, count: %d}
time: {end: 4.0, fluid_dt: 1.0e-3, dem_dt: 1.25e-5}
coupling: {two_way: true, inlet_ramp_time: 0.1}
)",
                  bed.velocity, bed.species, bed.diameter, bed.density, bed.youngs_modulus,
                  bed.poisson_ratio, bead_count);
    return text;
}

class CouplingFluidized : public ::testing::TestWithParam<Bed> {};

TEST_P(CouplingFluidized, PressureDropAndExpansion) {
    const Bed& bed = GetParam();
    const parallel::Communicator world;
    const config::Case c = config::parseCase(caseText(bed), "fluidized.yaml");
    const app::Domain domain = app::buildDomain(c, world);
    particles::ParticleStore store;
    app::CoupledLoop loop(c, domain, world, store);

    // The section of the mesh's wall polygon (what the inflow passes through).
    Real volume_sum = 0;
    for (const Real v : domain.mesh.cellVolumes())
        volume_sum += v;
    const Real area = volume_sum / (domain.mesh.layerZ().back() - domain.mesh.layerZ().front());
    const Real volume = coupling::particleVolume(bed.diameter);
    const Real weight = bead_count * (bed.density - 1000) * volume * 9.81 / area;

    const Real t_end = 4.0, t_average = 1.5;
    const auto steps = std::lround(t_end / loop.fluidTimeStep());
    Real sum = 0, height = 0, max_imbalance = 0, on_bottom = 0;
    long samples = 0;
    for (long s = 1; s <= steps; ++s) {
        loop.setInletVelocity(app::inletVelocityAt(c, loop.time() + loop.fluidTimeStep()));
        const app::CouplingStepReport report = loop.step();
        max_imbalance = std::max(max_imbalance, report.balance.relative_imbalance);
        if (report.time > t_average + 1e-9) {
            sum += report.fluid.inlet_pressure;
            height += report.mean_particle_height;
            for (std::size_t i = 0; i < store.numOwned(); ++i)
                on_bottom += store.position[i].z() < store.radius[i] ? 1.0 : 0.0;
            ++samples;
        }
    }
    const Real drop = sum / static_cast<Real>(samples);
    const Real bed_height = 2 * height / static_cast<Real>(samples);
    const Real eps = 1 - bead_count * volume / (area * bed_height);

    coupling::GidaspowDrag capped;
    capped.newton_cap = true;
    const auto terminal = [&](const coupling::DragLaw& law) {
        return coupling::terminalVelocity(law, bed.diameter, bed.density, 1000, 1e-3, 9.81);
    };
    const Real v_t = terminal(capped), v_t_uncapped = terminal(coupling::GidaspowDrag{});
    const Real v_t_paper = bed.density > 3000 ? 0.671 : 0.473;
    const Real n = 2.4, wall = std::pow(10.0, -bed.diameter / 0.0254);
    const auto richardsonZaki = [&](Real v_i) { return std::pow(bed.velocity / v_i, 1 / n); };
    const Real eps_rz = richardsonZaki(v_t * wall);
    std::printf("%d %s beads at U = %.3f m/s: mean Delta p_rgh over %.1f-%.1f s = %.2f Pa, "
                "buoyant weight / area = %.2f Pa (%+.2f %%); beads touching the distributor "
                "%.2f on average; max momentum imbalance %.2e\n",
                bead_count, bed.species, bed.velocity, t_average, t_end, drop, weight,
                100 * (drop / weight - 1), world.sum(on_bottom) / static_cast<Real>(samples),
                max_imbalance);
    std::printf("  bed height %.4f m, voidage %.4f; Richardson-Zaki (n = 2.4, v_i = v_t "
                "10^(-d/D)) with v_t %.4f m/s (capped): %.4f (%+.1f %%); with the uncapped v_t "
                "%.4f: %.4f (%+.1f %%); with the paper's v_t %.3f: %.4f (%+.1f %%); without the "
                "wall correction (capped v_t): %.4f\n",
                bed_height, eps, v_t, eps_rz, 100 * (eps / eps_rz - 1), v_t_uncapped,
                richardsonZaki(v_t_uncapped * wall),
                100 * (eps / richardsonZaki(v_t_uncapped * wall) - 1), v_t_paper,
                richardsonZaki(v_t_paper * wall),
                100 * (eps / richardsonZaki(v_t_paper * wall) - 1), richardsonZaki(v_t));
    // Garside & Al-Dibouni (1977), as docs/models.md 2.5 writes it: (5.1 − n)/(n − 2.7) = 0.1
    // Re_t^0.9, intercept v_t (1 − (d/D)^1.5) (Munroe's wall factor), capped v_t.
    const Real re_t = 1000 * bed.diameter * v_t / 1e-3;
    const Real x = 0.1 * std::pow(re_t, 0.9);
    const Real n_ga = (5.1 + 2.7 * x) / (1 + x);
    const Real v_i_ga = v_t * (1 - std::pow(bed.diameter / 0.0254, 1.5));
    const Real eps_ga = std::pow(bed.velocity / v_i_ga, 1 / n_ga);
    std::printf("  Garside-Al-Dibouni (n = %.3f at Re_t = %.0f, v_i = v_t (1 - (d/D)^1.5) = %.4f "
                "m/s): %.4f (%+.1f %%); the bed's %.4f %s between it and the reference %.4f\n",
                n_ga, re_t, v_i_ga, eps_ga, 100 * (eps / eps_ga - 1), eps,
                (eps - eps_ga) * (eps - eps_rz) <= 0 ? "lies" : "does not lie", eps_rz);
    // The drag law's own homogeneous 1-D balance (postproc/equilibrium.py): at rest in a uniform
    // bed the dynamic pressure gradient carries the beads' drag, so each feels β U/ε² (U/ε the
    // interstitial speed) and ε is where that equals its buoyant weight. Gidaspow as
    // docs/models.md 2.2 writes it gives each branch in closed form, a reference independent of
    // the code's law:
    //  - dense, β/V_p = 150 (1 − ε) μ/(ε d²) + 1.75 ρ_f (U/ε)/d: the cubic
    //    Δρ g ε³ + a ε − (a + b) = 0, a = 150 μ U/d², b = 1.75 ρ_f U²/d, one real root (Cardano);
    //  - dilute, C_d (U/ε) = 24 ν/(d ε) (1 + 0.15 Re^0.687) with Re = d U/ν (ε cancels):
    //    ε^4.65 = (3/4) ρ_f c U/(d Δρ g), c = 24 ν (1 + 0.15 Re^0.687)/d.
    // A dense root above the switch (0.8) with a dilute one below it leaves no balance: the law's
    // jump straddles the weight and the bed sits at the switch.
    const Real mu = 1e-3, rho_f = 1000, nu = mu / rho_f, buoyant = (bed.density - rho_f) * 9.81;
    const Real a = 150 * mu * bed.velocity / (bed.diameter * bed.diameter);
    const Real b = 1.75 * rho_f * bed.velocity * bed.velocity / bed.diameter;
    const Real p = a / buoyant, q = -(a + b) / buoyant; // ε³ + p ε + q = 0
    const Real root = std::sqrt(q * q / 4 + p * p * p / 27);
    const Real eps_dense = std::cbrt(-q / 2 + root) + std::cbrt(-q / 2 - root);
    const Real re = bed.diameter * bed.velocity / nu;
    const Real cd_factor = 24 * nu * (1 + 0.15 * std::pow(re, 0.687)) / bed.diameter;
    const Real eps_dilute =
        std::pow(0.75 * rho_f * cd_factor * bed.velocity / (bed.diameter * buoyant), 1 / 4.65);
    const Real eps_equilibrium =
        eps_dense <= 0.8 ? eps_dense : (eps_dilute > 0.8 ? eps_dilute : 0.8);
    const auto force = [&](Real e) { // the code's law, on the bead at ε
        coupling::DragInput in;
        in.eps = e;
        in.slip = Vec3(0, 0, bed.velocity / e);
        in.diameter = bed.diameter;
        in.fluid_density = rho_f;
        in.fluid_viscosity = mu;
        return coupling::dragCoefficient(coupling::GidaspowDrag{}, in) * bed.velocity / (e * e);
    };
    const Real weight_of_one = buoyant * volume;
    if (eps_equilibrium != 0.8) {
        EXPECT_NEAR(force(eps_equilibrium), weight_of_one, 1e-9 * weight_of_one);
    } else { // the dense branch still lifts the bead at the switch, the dilute one no longer
        EXPECT_GT(force(0.8), weight_of_one);
        EXPECT_LT(force(0.8 + 1e-9), weight_of_one);
    }
    std::printf("  Gidaspow's own homogeneous equilibrium: %.4f (dense root %.4f, dilute %.4f); "
                "the bed %+.1f %% (bandwidth %g d)\n",
                eps_equilibrium, eps_dense, eps_dilute, 100 * (eps / eps_equilibrium - 1),
                c.coupling.bandwidth);
    EXPECT_NEAR(drop, weight, 0.02 * weight);
    EXPECT_NEAR(eps, eps_rz, 0.10 * eps_rz);
    // Against the law's own balance the only model error left is the bed's: ε from h = twice
    // the mean bead height assumes a uniform bed, while its top is smeared over about one
    // bandwidth (σ ≈ 1.4 d ≈ 8 mm of a 0.11–0.21 m bed) and the beads on the distributor are
    // packed; measured −0.5 to −4.9 %. 10 %, the issue's bound for the reference above.
    EXPECT_NEAR(eps, eps_equilibrium, 0.10 * eps_equilibrium);
    // Deposit and sample are transposes: the exchange balances to round-off.
    EXPECT_LT(max_imbalance, 1e-10);
}

// Species 1 (alumina) and 2 (aluminum) of the paper at its two flow rates.
INSTANTIATE_TEST_SUITE_P(PaperBeads, CouplingFluidized,
                         ::testing::Values(Bed{"alumina", 0.006, 3690, 3.0e8, 0.21, 0.137},
                                           Bed{"alumina", 0.006, 3690, 3.0e8, 0.21, 0.164},
                                           Bed{"aluminum", 0.0048, 2760, 7.1e7, 0.34, 0.137},
                                           Bed{"aluminum", 0.0048, 2760, 7.1e7, 0.34, 0.164}),
                         [](const ::testing::TestParamInfo<Bed>& param_info) {
                             return std::string(param_info.param.species) +
                                    (param_info.param.velocity < 0.15 ? "_0137" : "_0164");
                         });

} // namespace
} // namespace tubebed
