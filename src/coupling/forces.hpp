#pragma once
// Fluid forces on one particle: pure functions of two small structs, the fluid state averaged
// over the particle's support (FluidAtParticle, from VoidFraction::sample) and the particle's
// own state. SI units. Forces (all switchable; defaults as the paper's CFDEM run):
//   drag               F_d = β (u_f − v_p), β from the drag law (drag.hpp), kg/s;
//   pressure gradient  F_p = −V_p ∇p (CFDEM gradPForce);
//   viscous stress     F_τ = V_p ∇·τ (CFDEM viscForce);
//   buoyancy           −ρ_f V_p g, added only when ∇p excludes the hydrostatic part (the fluid's
//                      modified pressure p_rgh = p − ρ_f g·x) or the pressure-gradient force is
//                      off — with the static p, −V_p∇p already holds it;
//   virtual mass       F_vm = C_vm ρ_f V_p (Du_f/Dt − dv_p/dt), C_vm = 0.5 and no ε factor by
//                      default (CFDEM virtualMassForce; the classical added mass of a lone
//                      sphere); `paper` form: C_vm (1 − ε), as the paper prints it. Split into
//                      the explicit part C ρ_f V_p Du_f/Dt and the added mass m_a = C ρ_f V_p,
//                      which the integrator treats implicitly: (m + m_a) dv/dt = F_other + F_expl.
// Model A (Zhou et al., J. Fluid Mech. 661 (2010) 482, set II; the paper's form): the fluid
// carries −ε∇p and ∇·(ετ) itself, so only drag and virtual mass react on the fluid.

#include "core/types.hpp"
#include "coupling/drag.hpp"

#include <span>

namespace tubebed::coupling {

struct FluidAtParticle {
    Real eps = 1;
    Vec3 velocity = Vec3::Zero();              // u_f, m/s
    Vec3 pressure_gradient = Vec3::Zero();     // ∇p, Pa/m (see PressureKind)
    Vec3 stress_divergence = Vec3::Zero();     // ∇·τ, N/m³
    Vec3 material_acceleration = Vec3::Zero(); // Du_f/Dt, m/s²
    Real density = 0;                          // ρ_f, kg/m³
    Real viscosity = 0;                        // μ_f, Pa·s
};

struct ParticleState {
    Real diameter = 0;
    Vec3 velocity = Vec3::Zero(); // v_p, m/s
    // The particle's mean dv/dt over the last fluid step, m/s²: only for the fluid's share of
    // the implicit added-mass force (−m_a dv/dt), which the DEM applies to the particle.
    Vec3 acceleration = Vec3::Zero();
};

enum class VirtualMassForm { code, paper };
enum class PressureKind { static_pressure, modified_pressure };

struct ForceSettings {
    DragSettings drag;
    bool pressure_gradient = true;
    bool viscous = true;
    bool virtual_mass = true;
    Real virtual_mass_coefficient = 0.5;
    VirtualMassForm virtual_mass_form = VirtualMassForm::code;
    PressureKind pressure = PressureKind::static_pressure;
    Vec3 gravity = Vec3(0, 0, -9.81);
};

struct ParticleFluidForce {
    Real drag_coefficient = 0; // β, kg/s
    Vec3 drag = Vec3::Zero();  // β (u_f − v_p)
    Vec3 pressure_gradient = Vec3::Zero();
    Vec3 viscous = Vec3::Zero();
    Vec3 buoyancy = Vec3::Zero();
    Vec3 virtual_mass_explicit = Vec3::Zero(); // C ρ_f V_p Du_f/Dt
    Real added_mass = 0;                       // C ρ_f V_p, kg

    // Held on the particle during the DEM sub-steps, besides contacts and gravity; the integrator
    // adds −added_mass·dv/dt implicitly.
    Vec3 held() const {
        return drag + pressure_gradient + viscous + buoyancy + virtual_mass_explicit;
    }
    // Force on the particle whose reaction goes to the fluid (model A): drag + virtual mass.
    Vec3 exchanged(const Vec3& particle_acceleration) const {
        return drag + virtual_mass_explicit - added_mass * particle_acceleration;
    }
};

ParticleFluidForce fluidForce(const ForceSettings& settings, const DragLaw& law,
                              const FluidAtParticle& fluid, const ParticleState& particle);

// Every particle, with the drag law dispatched once around the loop. Throws Fault naming the
// index if ε ∉ (0, 1] (a void fraction model driven below its floor reaches here).
void fluidForces(const ForceSettings& settings, std::span<const FluidAtParticle> fluid,
                 std::span<const ParticleState> particles, std::span<ParticleFluidForce> out);

// Settling velocity of a lone sphere in still fluid of fraction eps: β(v) v = (ρ_p − ρ_f) V_p g
// (drag balances the buoyant weight; added mass plays no part at steady state), by bisection
// to 1e-12 relative. m/s, positive.
Real terminalVelocity(const DragLaw& law, Real diameter, Real particle_density, Real fluid_density,
                      Real fluid_viscosity, Real gravity, Real eps = 1);

} // namespace tubebed::coupling
