#pragma once
// Hertz normal force with restitution-based damping and a Mindlin tangential spring with
// history and the Coulomb limit: LIGGGHTS `gran model hertz tangential history`, equivalent
// to Tsuji et al., Powder Technol. 71 (1992) 239 (docs/models.md 3.1–3.2).
//
//   S_n = 2Y*√(R*δ),  k_n = (4/3)Y*√(R*δ),  S_t = k_t = 8G*√(R*δ)
//   γ_n = −2√(5/6) β √(S_n m*),  γ_t = −2√(5/6) β √(S_t m*)
//   F_n = (k_n δ − γ_n v_n) n,  v_n = v_rel·n (negative while approaching)
//   δ_t ← rotate(δ_t) + v_t Δt;  F_t = −k_t δ_t − γ_t v_t
//   if k_t|δ_t| > μ|F_n|:  F_t = −μ|F_n| δ_t/|δ_t|,  δ_t = −F_t/k_t  (no damping while sliding)
//
// F_n may turn tensile at the end of a contact (LIGGGHTS's default, limitForce off); that
// keeps the restitution coefficient velocity independent. Valid for δ ≪ R* (Hertz) and Y >
// 5e6 Pa (LIGGGHTS's own restriction). History rotation: the stored displacement is projected
// onto the current tangent plane and rescaled to its previous length (a rigid rotation of the
// contact frame, as LAMMPS's granular history does), so a spinning pair keeps its spring.

#include "dem/contact/kinematics.hpp"

#include <cmath>

namespace tubebed::dem {

struct HertzMindlin {
    static constexpr const char* name = "hertz_mindlin";

    // k_n = stiffness_n √δ, k_t = stiffness_t √δ, γ_n = damping_n δ^{1/4}, γ_t = damping_t δ^{1/4}:
    // stiffness_n = (4/3)Y*√R*, stiffness_t = 8G*√R*, damping_n = −2√(5/6) β √(2Y*√R* m*),
    // damping_t = −2√(5/6) β √(8G*√R* m*).
    static PairConstants constants(const PairMaterial& m, Real effective_radius,
                                   Real effective_mass) {
        constexpr Real two_root_five_sixths = 1.8257418583505538; // 2√(5/6)
        const Real root_r = std::sqrt(effective_radius);
        PairConstants c;
        c.stiffness_n = (4.0 / 3.0) * m.effective_youngs * root_r;
        c.stiffness_t = 8 * m.effective_shear * root_r;
        c.damping_n = -two_root_five_sixths * m.beta *
                      std::sqrt(2 * m.effective_youngs * root_r * effective_mass);
        c.damping_t = -two_root_five_sixths * m.beta * std::sqrt(c.stiffness_t * effective_mass);
        c.friction = m.friction;
        c.rolling_friction = m.rolling_friction;
        return c;
    }

    // shear_displacement: the pair's δ_t (m), updated in place. dt: the DEM step (s).
    [[gnu::always_inline]] static ContactForce
    force(const PairKinematics& k, const PairConstants& c, Real dt, Vec3& shear_displacement) {
        const Real root = std::sqrt(k.overlap);
        const Real quarter = std::sqrt(root);
        const Real stiffness_t = c.stiffness_t * root;
        const Real v_n = k.relative_velocity.dot(k.normal);
        const Real f_n = c.stiffness_n * root * k.overlap - c.damping_n * quarter * v_n;
        ContactForce out;
        out.normal = f_n * k.normal;

        const Vec3 v_t = k.relative_velocity - v_n * k.normal;
        rotateIntoTangentPlane(shear_displacement, k.normal);
        shear_displacement += v_t * dt;
        const Real spring_squared = stiffness_t * stiffness_t * shear_displacement.squaredNorm();
        const Real limit = c.friction * std::abs(f_n);
        if (spring_squared > limit * limit) {
            // Coulomb: the spring slips back to the length that carries μ|F_n|.
            const Real scale = limit / std::sqrt(spring_squared);
            out.tangential = -(scale * stiffness_t) * shear_displacement;
            shear_displacement *= scale;
            out.sliding = true;
        } else {
            out.tangential = -stiffness_t * shear_displacement - (c.damping_t * quarter) * v_t;
        }
        return out;
    }

    static void rotateIntoTangentPlane(Vec3& displacement, const Vec3& normal) {
        const Real along_normal = displacement.dot(normal);
        if (along_normal == 0)
            return;
        const Real length_squared = displacement.squaredNorm();
        displacement -= along_normal * normal;
        const Real projected_squared = displacement.squaredNorm();
        if (!(projected_squared > 0))
            return;
        // Rescale to the old length. A contact frame that turned by a small angle (a resting
        // bed: ~1e-9 rad a step) needs 1 + ½(a/p)², exact to round-off below a/p = 1e-4.
        const Real ratio = along_normal * along_normal / projected_squared;
        displacement *=
            ratio < 1e-8 ? 1 + 0.5 * ratio : std::sqrt(length_squared / projected_squared);
    }

    // Elastic energy stored in the normal spring, (8/15) Y* √R* δ^{5/2} = (2/5) stiffness_n
    // δ^{5/2}.
    static Real normalEnergy(Real overlap, const PairConstants& c) {
        return 0.4 * c.stiffness_n * std::pow(overlap, 2.5);
    }
};

} // namespace tubebed::dem
