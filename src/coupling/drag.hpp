#pragma once
// Drag laws: pure functions of the local state giving the per-particle drag coefficient
// β (kg/s) such that the drag on the particle is F_d = β (u_f − v_p). SI units throughout;
// ε the fluid fraction around the particle, φ_s = 1 − ε, U = |u_f − v_p| (interstitial slip),
// ν = μ/ρ_f, V_p = π d³/6, Re = d ε U / ν (the superficial-slip Reynolds number, as CFDEM and
// Di Felice define it). Validity: 0 < ε ≤ 1, d > 0, any U ≥ 0 (both laws are finite as U → 0).
// The chosen law is one value of DragLaw; the registry (drag_registry.cpp) maps names to it.

#include "core/name_registry.hpp"
#include "core/types.hpp"

#include <cmath>
#include <variant>

namespace tubebed::coupling {

struct DragInput {
    Real eps = 1;             // fluid fraction, (0, 1]
    Vec3 slip = Vec3::Zero(); // u_f − v_p, m/s
    Real diameter = 0;        // m
    Real fluid_density = 0;   // kg/m³
    Real fluid_viscosity = 0; // dynamic, Pa·s
};

inline Real particleVolume(Real diameter) {
    return constants::pi * diameter * diameter * diameter / 6;
}

// Gidaspow (1994): Ergun (1952) for ε ≤ 0.8, Wen & Yu (1966) above, coded as CFDEM's
// GidaspowDrag (docs/models.md 2.2), which the paper ran. Per unit particle volume:
//   ε ≤ 0.8:  β/V_p = 150 φ_s μ / (ε d² ψ²) + 1.75 ρ_f U / (d ψ)        (ψ sphericity, 1)
//   ε > 0.8:  β/V_p = (3/4) ρ_f ε C_d U / (d ε^2.65),
//             C_d U = 24 ν/(d ε) (1 + 0.15 Re^0.687)              (Schiller–Naumann)
// which equals the textbook β_g = 150 φ_s² μ/(ε d²) + 1.75 φ_s ρ U/d resp.
// (3/4) C_d ε φ_s ρ U ε^-2.65 / d with F = β_g V_p/φ_s (u − v).
// C_d above Re = 1000: CFDEM applies no cap (newton_cap = false, the default, as the paper
// ran); the textbook Wen–Yu caps C_d at 0.44 for Re ≥ 1000 (newton_cap = true). Our beads
// settle at Re ≈ 2000–4000, where the uncapped C_d is 0.28–0.35 and the terminal velocity
// correspondingly higher (see the drag tests for the numbers).
// The law jumps at ε = 0.8 (by a factor 2–3 at bed slip velocities; drag tests report it).
struct GidaspowDrag {
    bool newton_cap = false;
    Real sphericity = 1;
    Real switch_eps = 0.8;

    Real ergunPerVolume(const DragInput& in) const {
        const Real slip = in.slip.norm();
        const Real d = in.diameter;
        return 150 * (1 - in.eps) * in.fluid_viscosity /
                   (in.eps * d * d * sphericity * sphericity) +
               1.75 * in.fluid_density * slip / (d * sphericity);
    }
    Real wenYuPerVolume(const DragInput& in) const {
        const Real slip = in.slip.norm();
        const Real d = in.diameter;
        const Real nu = in.fluid_viscosity / in.fluid_density;
        const Real re = d * in.eps * slip / nu;
        Real cd_slip = 24 * nu / (d * in.eps) * (1 + 0.15 * std::pow(re, 0.687));
        if (newton_cap && re >= 1000)
            cd_slip = 0.44 * slip;
        return 0.75 * in.fluid_density * in.eps * cd_slip / (d * std::pow(in.eps, 2.65));
    }
    Real operator()(const DragInput& in) const {
        const Real per_volume = in.eps > switch_eps ? wenYuPerVolume(in) : ergunPerVolume(in);
        return particleVolume(in.diameter) * per_volume;
    }
};

// Di Felice (1994), Int. J. Multiphase Flow 20, 153, coded as CFDEM's DiFeliceDrag
// (docs/models.md 2.3):  F = (1/8) C_d ρ_f π d² ε^(2−χ) U (u_f − v_p),
//   C_d = (0.63 + 4.8/√Re)²  (Dallavalle),   χ = 3.7 − 0.65 exp(−(1.5 − log₁₀Re)²/2),
// i.e. the single-sphere drag at the superficial slip εU times ε^−χ. χ → 3.7 as Re → 0. C_d U is
// evaluated as (0.63 √U + 4.8 √(ν/(dε)))², finite at U = 0. Fitted for 1e-2 < Re < 1e4.
struct DiFeliceDrag {
    static Real chi(Real re) {
        if (!(re > 0))
            return 3.7;
        const Real x = 1.5 - std::log10(re);
        return 3.7 - 0.65 * std::exp(-0.5 * x * x);
    }
    Real operator()(const DragInput& in) const {
        const Real slip = in.slip.norm();
        const Real d = in.diameter;
        const Real nu = in.fluid_viscosity / in.fluid_density;
        const Real re = d * in.eps * slip / nu;
        const Real root = 0.63 * std::sqrt(slip) + 4.8 * std::sqrt(nu / (d * in.eps));
        const Real cd_slip = root * root;
        return 0.125 * cd_slip * in.fluid_density * constants::pi * d * d *
               std::pow(in.eps, 2 - chi(re));
    }
};

using DragLaw = std::variant<GidaspowDrag, DiFeliceDrag>;

enum class DragLawKind { gidaspow, di_felice };

const NameRegistry<DragLawKind>& dragLaws();

struct DragSettings {
    DragLawKind law = DragLawKind::gidaspow;
    bool newton_cap = false; // Gidaspow only: C_d = 0.44 for Re ≥ 1000
};

DragLaw makeDragLaw(const DragSettings& settings);

// β of whichever law `law` holds (one dispatch; loops should visit once outside instead).
inline Real dragCoefficient(const DragLaw& law, const DragInput& in) {
    return std::visit([&](const auto& l) { return l(in); }, law);
}

} // namespace tubebed::coupling
