// The block form of HertzMindlin::force (hertz_mindlin_block.hpp). Built with
// -fno-math-errno (a square root needs no library call to set errno, so the loop vectorizes)
// and -ffp-contract=off (no fused multiply-adds, which would round differently from the
// scalar kernel); one clone per vector width, picked for the running CPU at load time.
#include "dem/contact/hertz_mindlin_block.hpp"

#include <algorithm>
#include <cmath>

namespace tubebed::dem {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TUBEBED_VECTOR_CLONES                                                                      \
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define TUBEBED_VECTOR_CLONES
#endif

TUBEBED_VECTOR_CLONES
void hertzMindlinBlock(ContactBlock& b, std::size_t count, Real dt) {
    for (std::size_t p = 0; p < count; ++p) {
        // Kinematics, as the pair loop forms them.
        const Real distance = std::sqrt(b.distance_squared[p]);
        const Real inverse = 1 / distance;
        const Real n0 = b.separation[0][p] * inverse;
        const Real n1 = b.separation[1][p] * inverse;
        const Real n2 = b.separation[2][p] * inverse;
        const Real overlap = (b.radius_a[p] + b.radius_b[p]) - distance;
        const Real arm_a = b.radius_a[p] - 0.5 * overlap;
        const Real arm_b = b.radius_b[p] - 0.5 * overlap;
        const Real w0 = arm_a * b.omega_a[0][p] + arm_b * b.omega_b[0][p];
        const Real w1 = arm_a * b.omega_a[1][p] + arm_b * b.omega_b[1][p];
        const Real w2 = arm_a * b.omega_a[2][p] + arm_b * b.omega_b[2][p];
        const Real u0 = (b.velocity_a[0][p] - b.velocity_b[0][p]) - (w1 * n2 - w2 * n1);
        const Real u1 = (b.velocity_a[1][p] - b.velocity_b[1][p]) - (w2 * n0 - w0 * n2);
        const Real u2 = (b.velocity_a[2][p] - b.velocity_b[2][p]) - (w0 * n1 - w1 * n0);

        // Normal force.
        const Real root = std::sqrt(overlap);
        const Real quarter = std::sqrt(root);
        const Real stiffness_t = b.stiffness_t[p] * root;
        const Real v_n = (u0 * n0 + u1 * n1) + u2 * n2;
        const Real f_n = b.stiffness_n[p] * root * overlap - b.damping_n[p] * quarter * v_n;
        const Real t0 = u0 - v_n * n0;
        const Real t1 = u1 - v_n * n1;
        const Real t2 = u2 - v_n * n2;

        // History rotated into the tangent plane (HertzMindlin::rotateIntoTangentPlane).
        const Real s0 = b.shear[0][p];
        const Real s1 = b.shear[1][p];
        const Real s2 = b.shear[2][p];
        const Real along = (s0 * n0 + s1 * n1) + s2 * n2;
        const Real length_squared = (s0 * s0 + s1 * s1) + s2 * s2;
        const Real p0 = s0 - along * n0;
        const Real p1 = s1 - along * n1;
        const Real p2 = s2 - along * n2;
        const Real projected_squared = (p0 * p0 + p1 * p1) + p2 * p2;
        const Real ratio = along * along / projected_squared;
        const Real rescale =
            ratio < 1e-8 ? 1 + 0.5 * ratio : std::sqrt(length_squared / projected_squared);
        const bool unturned = along == 0;
        const bool rescaled = projected_squared > 0;
        Real r0 = unturned ? s0 : (rescaled ? p0 * rescale : p0);
        Real r1 = unturned ? s1 : (rescaled ? p1 * rescale : p1);
        Real r2 = unturned ? s2 : (rescaled ? p2 * rescale : p2);
        r0 = r0 + t0 * dt;
        r1 = r1 + t1 * dt;
        r2 = r2 + t2 * dt;

        // Tangential force and the Coulomb limit.
        const Real spring_squared = stiffness_t * stiffness_t * ((r0 * r0 + r1 * r1) + r2 * r2);
        const Real limit = b.friction[p] * std::abs(f_n);
        const bool sliding = spring_squared > limit * limit;
        const Real slip = limit / std::sqrt(spring_squared);
        const Real slip_stiffness = -(slip * stiffness_t);
        const Real damping = b.damping_t[p] * quarter;
        const Real f0 = sliding ? slip_stiffness * r0 : -stiffness_t * r0 - damping * t0;
        const Real f1 = sliding ? slip_stiffness * r1 : -stiffness_t * r1 - damping * t1;
        const Real f2 = sliding ? slip_stiffness * r2 : -stiffness_t * r2 - damping * t2;
        b.shear[0][p] = sliding ? r0 * slip : r0;
        b.shear[1][p] = sliding ? r1 * slip : r1;
        b.shear[2][p] = sliding ? r2 * slip : r2;

        b.force[0][p] = f_n * n0 + f0;
        b.force[1][p] = f_n * n1 + f1;
        b.force[2][p] = f_n * n2 + f2;
        b.lever[0][p] = n1 * f2 - n2 * f1;
        b.lever[1][p] = n2 * f0 - n0 * f2;
        b.lever[2][p] = n0 * f1 - n1 * f0;
        b.overlap[p] = overlap;
        b.overlap_ratio[p] = overlap / std::min(b.radius_a[p], b.radius_b[p]);
    }
}

} // namespace tubebed::dem
