// Drag laws and fluid force kernels against values computed here from the published formulas
// in their own notation (Ergun's pressure drop, Wen–Yu's β with Schiller–Naumann C_d, Di
// Felice's χ), the jump of Gidaspow at ε = 0.8, and the single-sphere terminal velocity each
// law gives for the two species of the reference scene.

#include "coupling/drag.hpp"
#include "coupling/forces.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

namespace tubebed::coupling {
namespace {

constexpr Real rho_f = 1000.0, mu_f = 1.0e-3, g = 9.81;
// The paper's species: alumina and aluminum beads.
constexpr Real d1 = 6.0e-3, rho1 = 3690.0, d2 = 4.8e-3, rho2 = 2760.0;
// The formulas are evaluated here in different algebra, so they agree to a few ulps.
constexpr Real algebra_tol = 1e-12;

DragInput input(Real eps, Real slip, Real d) {
    DragInput in;
    in.eps = eps;
    in.slip = Vec3(0, 0, slip);
    in.diameter = d;
    in.fluid_density = rho_f;
    in.fluid_viscosity = mu_f;
    return in;
}

// Ergun (1952): −dp/dz = 150 μ φ² U_s/(ε³ d²) + 1.75 ρ φ U_s²/(ε³ d), U_s = ε U superficial. With
// the fluid carrying ε∇p (model A), the drag per bed volume n β U balances ε (−dp/dz), n = φ/V_p.
Real ergunDragPerParticle(Real eps, Real slip, Real d) {
    const Real phi = 1 - eps, us = eps * slip;
    const Real dpdz = 150 * mu_f * phi * phi * us / (eps * eps * eps * d * d) +
                      1.75 * rho_f * phi * us * us / (eps * eps * eps * d);
    const Real n = phi / particleVolume(d);
    return eps * dpdz / (n * slip);
}

TEST(Drag, GidaspowDenseIsErgun) {
    const GidaspowDrag law;
    for (const Real slip : {1e-5, 1e-3, 0.05}) // Re from 0.03 (viscous) to 150 (inertial part)
        for (const Real eps : {0.4, 0.6, 0.8}) {
            const Real expected = ergunDragPerParticle(eps, slip, d1);
            EXPECT_NEAR(law(input(eps, slip, d1)), expected, algebra_tol * expected)
                << "eps " << eps << " slip " << slip;
        }
}

// Wen & Yu (1966) in Gidaspow's notation: β_g = (3/4) C_d ε φ ρ U ε^−2.65 / d with
// C_d = 24/(ε Re_p) (1 + 0.15 (ε Re_p)^0.687), Re_p = ρ d U/μ; per particle β_g V_p / φ.
Real wenYuPerParticle(Real eps, Real slip, Real d, bool cap) {
    const Real phi = 1 - eps;
    const Real re = eps * rho_f * d * slip / mu_f;
    Real cd = 24 / re * (1 + 0.15 * std::pow(re, 0.687));
    if (cap && re >= 1000)
        cd = 0.44;
    const Real beta_g = 0.75 * cd * eps * phi * rho_f * slip * std::pow(eps, -2.65) / d;
    return beta_g * particleVolume(d) / phi;
}

TEST(Drag, GidaspowDiluteIsWenYuWithSchillerNaumann) {
    GidaspowDrag uncapped, capped;
    capped.newton_cap = true;
    for (const Real slip : {1e-4, 0.01, 0.1, 0.5}) // Re up to 2850
        for (const Real eps : {0.81, 0.9, 0.99}) {
            const Real e1 = wenYuPerParticle(eps, slip, d1, false);
            const Real e2 = wenYuPerParticle(eps, slip, d1, true);
            EXPECT_NEAR(uncapped(input(eps, slip, d1)), e1, algebra_tol * e1);
            EXPECT_NEAR(capped(input(eps, slip, d1)), e2, algebra_tol * e2);
        }
    // Above Re = 1000 the cap raises the drag: C_d 0.44 against the uncapped SN value.
    const Real re = 0.95 * rho_f * d1 * 0.5 / mu_f;
    const Real cd_sn = 24 / re * (1 + 0.15 * std::pow(re, 0.687));
    std::printf("Wen-Yu at Re = %.0f: Schiller-Naumann C_d = %.4f, capped 0.44 (ratio %.3f)\n", re,
                cd_sn, 0.44 / cd_sn);
    EXPECT_NEAR(capped(input(0.95, 0.5, d1)) / uncapped(input(0.95, 0.5, d1)), 0.44 / cd_sn,
                algebra_tol);
}

TEST(Drag, DiFeliceChiAndForce) {
    // χ = 3.7 − 0.65 exp(−(1.5 − log₁₀Re)²/2): 3.05 at its minimum Re = 10^1.5, 3.7 as Re → 0.
    EXPECT_NEAR(DiFeliceDrag::chi(std::pow(10.0, 1.5)), 3.05, 1e-14);
    EXPECT_EQ(DiFeliceDrag::chi(0.0), 3.7);
    EXPECT_NEAR(DiFeliceDrag::chi(1e4), 3.7 - 0.65 * std::exp(-0.5 * 2.5 * 2.5), 1e-14);
    const DiFeliceDrag law;
    for (const Real slip : {1e-3, 0.05, 0.3})
        for (const Real eps : {0.45, 0.7, 1.0}) {
            // Di Felice (1994): F = F₀ ε^−χ, F₀ = ½ C_d ρ (π d²/4) (εU)², Re = ρ d ε U / μ.
            const Real re = rho_f * d2 * eps * slip / mu_f;
            const Real cd = std::pow(0.63 + 4.8 / std::sqrt(re), 2);
            const Real x = 1.5 - std::log10(re);
            const Real chi = 3.7 - 0.65 * std::exp(-0.5 * x * x);
            const Real f0 =
                0.5 * cd * rho_f * constants::pi * d2 * d2 / 4 * std::pow(eps * slip, 2);
            const Real expected = f0 * std::pow(eps, -chi);
            EXPECT_NEAR(law(input(eps, slip, d2)) * slip, expected, algebra_tol * expected)
                << "eps " << eps << " slip " << slip;
        }
    // Finite at zero slip: the Stokes limit 23.04 ν/(dε) of C_d U.
    const Real at_rest = law(input(0.6, 0.0, d2));
    const Real stokes =
        0.125 * 23.04 * mu_f / (d2 * 0.6) * constants::pi * d2 * d2 * std::pow(0.6, 2 - 3.7);
    EXPECT_NEAR(at_rest, stokes, 1e-12 * stokes);
}

TEST(Drag, GidaspowJumpAtEpsPointEight) {
    // The Ergun and Wen–Yu branches do not meet at ε = 0.8: report the jump β(0.8⁺)/β(0.8).
    const GidaspowDrag law;
    for (const Real d : {d1, d2})
        for (const Real slip : {0.01, 0.05, 0.137, 0.3}) {
            const Real below = law(input(0.8, slip, d));
            const Real above = law(input(std::nextafter(0.8, 1.0), slip, d));
            const Real expected =
                wenYuPerParticle(0.8, slip, d, false) / ergunDragPerParticle(0.8, slip, d);
            std::printf(
                "Gidaspow at eps = 0.8, d = %.1f mm, slip %.3f m/s: Wen-Yu / Ergun = %.3f\n",
                d * 1e3, slip, above / below);
            EXPECT_NEAR(above / below, expected, 1e-9);  // nextafter moves β by ~1e-16
            EXPECT_GT(std::abs(above / below - 1), 0.2); // a real jump, not round-off
        }
}

struct TerminalCase {
    const char* name;
    DragLaw law;
};

TEST(Drag, TerminalVelocityOfTheSceneSpecies) {
    GidaspowDrag capped;
    capped.newton_cap = true;
    const TerminalCase cases[] = {{"gidaspow (CFDEM, uncapped)", GidaspowDrag{}},
                                  {"gidaspow newton_cap", capped},
                                  {"di_felice", DiFeliceDrag{}}};
    const Real paper[] = {0.671, 0.473};
    const Real diameter[] = {d1, d2}, density[] = {rho1, rho2};
    for (const auto& c : cases)
        for (int s = 0; s < 2; ++s) {
            const Real v = terminalVelocity(c.law, diameter[s], density[s], rho_f, mu_f, g);
            const Real weight = (density[s] - rho_f) * particleVolume(diameter[s]) * g;
            const Real drag = dragCoefficient(c.law, input(1.0, v, diameter[s])) * v;
            EXPECT_NEAR(drag, weight, 1e-10 * weight); // bisection to 1e-12 in v
            std::printf("terminal velocity, species %d, %-27s %.4f m/s (Re %.0f), paper %.3f: "
                        "%+.1f %%\n",
                        s + 1, c.name, v, rho_f * v * diameter[s] / mu_f, paper[s],
                        100 * (v / paper[s] - 1));
        }
    // Closed forms: capped, Re > 1000 ⇒ Newton, v = √(4 g d Δρ / (3·0.44 ρ)).
    for (int s = 0; s < 2; ++s) {
        const Real newton =
            std::sqrt(4 * g * diameter[s] * (density[s] - rho_f) / (3 * 0.44 * rho_f));
        EXPECT_NEAR(terminalVelocity(capped, diameter[s], density[s], rho_f, mu_f, g), newton,
                    1e-10);
    }
    // Di Felice's law at ε = 1 is Dallavalle's C_d = (0.63 + 4.8/√Re)²: its terminal velocity
    // solved here on its own, by iterating v = √(4 g d Δρ / (3 ρ C_d(Re(v)))) (C_d changes
    // slowly with Re up here, so 200 rounds converge to round-off), against the code's
    // bisection to 1e-12 in v. About 0.65 and 0.45 m/s.
    for (int s = 0; s < 2; ++s) {
        Real v = 0.5;
        for (int k = 0; k < 200; ++k) {
            const Real re = rho_f * v * diameter[s] / mu_f;
            const Real cd = (0.63 + 4.8 / std::sqrt(re)) * (0.63 + 4.8 / std::sqrt(re));
            v = std::sqrt(4 * g * diameter[s] * (density[s] - rho_f) / (3 * rho_f * cd));
        }
        std::printf("Dallavalle terminal velocity, species %d: %.6f m/s\n", s + 1, v);
        EXPECT_NEAR(terminalVelocity(DiFeliceDrag{}, diameter[s], density[s], rho_f, mu_f, g), v,
                    1e-10);
    }
}

TEST(Forces, PressureViscousBuoyancyAndVirtualMass) {
    ForceSettings settings;
    const DragLaw law = makeDragLaw(settings.drag);
    FluidAtParticle fluid;
    fluid.eps = 0.7;
    fluid.density = rho_f;
    fluid.viscosity = mu_f;
    fluid.pressure_gradient = Vec3(1.0, -2.0, -rho_f * g); // hydrostatic + a lateral part
    fluid.stress_divergence = Vec3(0.5, 0.25, -1.0);
    fluid.material_acceleration = Vec3(0.0, 0.1, 0.3);
    ParticleState p;
    p.diameter = d1;
    const Real vp = particleVolume(d1);
    const ParticleFluidForce f = fluidForce(settings, law, fluid, p);
    EXPECT_TRUE(f.pressure_gradient.isApprox(-vp * fluid.pressure_gradient, 1e-15));
    EXPECT_TRUE(f.viscous.isApprox(vp * fluid.stress_divergence, 1e-15));
    EXPECT_EQ(f.buoyancy, Vec3::Zero()); // static pressure: −V∇p holds the buoyancy
    EXPECT_NEAR(f.added_mass, 0.5 * rho_f * vp, 1e-15 * rho_f * vp); // no ε factor by default
    EXPECT_TRUE(
        f.virtual_mass_explicit.isApprox(f.added_mass * fluid.material_acceleration, 1e-15));

    // The paper's printed form multiplies by (1 − ε).
    ForceSettings paper = settings;
    paper.virtual_mass_form = VirtualMassForm::paper;
    EXPECT_NEAR(fluidForce(paper, law, fluid, p).added_mass, 0.5 * 0.3 * rho_f * vp, 1e-18);

    // Modified pressure (hydrostatics removed) plus explicit buoyancy gives the same force.
    ForceSettings modified = settings;
    modified.pressure = PressureKind::modified_pressure;
    FluidAtParticle rgh = fluid;
    rgh.pressure_gradient -= rho_f * settings.gravity; // ∇p_rgh = ∇p − ρ g
    const ParticleFluidForce m = fluidForce(modified, law, rgh, p);
    EXPECT_TRUE((m.pressure_gradient + m.buoyancy).isApprox(f.pressure_gradient, 1e-14));
}

TEST(Forces, EarlyAccelerationFromRestHasTheAddedMass) {
    // Sphere at rest in still fluid, static pressure ∇p = ρ g: the integrator solves
    // (m + m_a) a = m g + F_held, which must give a = (ρ_p − ρ_f) g / (ρ_p + C ρ_f).
    ForceSettings settings;
    const DragLaw law = makeDragLaw(settings.drag);
    FluidAtParticle fluid;
    fluid.density = rho_f;
    fluid.viscosity = mu_f;
    fluid.pressure_gradient = rho_f * settings.gravity;
    for (int s = 0; s < 2; ++s) {
        const Real d = s == 0 ? d1 : d2, rho = s == 0 ? rho1 : rho2;
        ParticleState p;
        p.diameter = d;
        const ParticleFluidForce f = fluidForce(settings, law, fluid, p);
        const Real m = rho * particleVolume(d);
        const Vec3 a = (m * settings.gravity + f.held()) / (m + f.added_mass);
        const Real expected = (rho - rho_f) * 9.81 / (rho + 0.5 * rho_f);
        EXPECT_NEAR(-a.z(), expected, 1e-12 * expected);
        std::printf("species %d: initial acceleration %.4f m/s² (%.3f g)\n", s + 1, -a.z(),
                    -a.z() / 9.81);
    }
}

TEST(Forces, BadVoidFractionIsAFault) {
    ForceSettings settings;
    FluidAtParticle fluid;
    fluid.density = rho_f;
    fluid.viscosity = mu_f;
    fluid.eps = -0.2; // what centroid gives when a cell is smaller than the particle
    ParticleState p;
    p.diameter = d1;
    std::vector<FluidAtParticle> fluids{fluid};
    std::vector<ParticleState> particles{p};
    std::vector<ParticleFluidForce> out(1);
    EXPECT_THROW(fluidForces(settings, fluids, particles, out), Fault);
}

TEST(Registry, NamesMapToLawsAndUnknownNamesListTheChoices) {
    EXPECT_EQ(dragLaws().require("gidaspow"), DragLawKind::gidaspow);
    EXPECT_EQ(dragLaws().require("di_felice"), DragLawKind::di_felice);
    try {
        dragLaws().require("koch_hill");
        FAIL() << "no exception";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("gidaspow, di_felice"), std::string::npos);
    }
}

} // namespace
} // namespace tubebed::coupling
