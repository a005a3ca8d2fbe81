// The block form of HertzMindlin::force (hertz_mindlin_block.hpp). Built with
// -fno-math-errno (a square root needs no library call to set errno, so the loop vectorizes),
// -fno-trapping-math (below AVX-512 the selects evaluate both sides)
// and -ffp-contract=off (no fused multiply-adds, which would round differently from the
// scalar kernel); one clone per vector width, picked for the running CPU at load time.
#include "dem/contact/hertz_mindlin_block.hpp"

#include "core/vector_clones.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace tubebed::dem {

namespace {

// The law's constants of entry q: its own columns, or one set for the whole block.
struct ColumnConstants {
    const LawColumns& c;
    Real stiffness_n(std::size_t q) const { return c.stiffness_n[q]; }
    Real stiffness_t(std::size_t q) const { return c.stiffness_t[q]; }
    Real damping_n(std::size_t q) const { return c.damping_n[q]; }
    Real damping_t(std::size_t q) const { return c.damping_t[q]; }
    Real friction(std::size_t q) const { return c.friction[q]; }
};
struct SharedConstants {
    const PairConstants& c;
    Real stiffness_n(std::size_t) const { return c.stiffness_n; }
    Real stiffness_t(std::size_t) const { return c.stiffness_t; }
    Real damping_n(std::size_t) const { return c.damping_n; }
    Real damping_t(std::size_t) const { return c.damping_t; }
    Real friction(std::size_t) const { return c.friction; }
};

// HertzMindlin::force on a contact of normal n, overlap δ and relative velocity u whose shear
// displacement was s: its force (normal + tangential), F_t and the updated shear.
struct LawResult {
    Real force[3];
    Real tangential[3];
    Real shear[3];
};
template <typename Constants>
[[gnu::always_inline]] inline LawResult lawOf(const Constants& constants, std::size_t q,
                                              const Real n[3], Real overlap, const Real u[3],
                                              const Real s[3], Real dt) {
    const Real root = std::sqrt(overlap);
    const Real quarter = std::sqrt(root);
    const Real stiffness_t = constants.stiffness_t(q) * root;
    const Real v_n = (u[0] * n[0] + u[1] * n[1]) + u[2] * n[2];
    const Real f_n =
        constants.stiffness_n(q) * root * overlap - constants.damping_n(q) * quarter * v_n;
    const Real t[3] = {u[0] - v_n * n[0], u[1] - v_n * n[1], u[2] - v_n * n[2]};

    // History rotated into the tangent plane (HertzMindlin::rotateIntoTangentPlane).
    const Real along = (s[0] * n[0] + s[1] * n[1]) + s[2] * n[2];
    const Real length_squared = (s[0] * s[0] + s[1] * s[1]) + s[2] * s[2];
    const Real p[3] = {s[0] - along * n[0], s[1] - along * n[1], s[2] - along * n[2]};
    const Real projected_squared = (p[0] * p[0] + p[1] * p[1]) + p[2] * p[2];
    const Real ratio = along * along / projected_squared;
    const Real rescale =
        ratio < 1e-8 ? 1 + 0.5 * ratio : std::sqrt(length_squared / projected_squared);
    const bool unturned = along == 0;
    const bool rescaled = projected_squared > 0;
    Real r[3];
    for (int k = 0; k < 3; ++k)
        r[k] = (unturned ? s[k] : (rescaled ? p[k] * rescale : p[k])) + t[k] * dt;

    // Tangential force and the Coulomb limit.
    const Real spring_squared =
        stiffness_t * stiffness_t * ((r[0] * r[0] + r[1] * r[1]) + r[2] * r[2]);
    const Real limit = constants.friction(q) * std::abs(f_n);
    const bool sliding = spring_squared > limit * limit;
    const Real slip = limit / std::sqrt(spring_squared);
    const Real slip_stiffness = -(slip * stiffness_t);
    const Real damping = constants.damping_t(q) * quarter;
    LawResult out;
    for (int k = 0; k < 3; ++k) {
        out.tangential[k] = sliding ? slip_stiffness * r[k] : -stiffness_t * r[k] - damping * t[k];
        out.shear[k] = sliding ? r[k] * slip : r[k];
        out.force[k] = f_n * n[k] + out.tangential[k];
    }
    return out;
}

// The same on entry q of the columns: writes its force and updated shear, returns F_t.
struct Tangential {
    Real force[3];
};
template <typename Constants>
[[gnu::always_inline]] inline Tangential law(LawColumns& c, const Constants& constants,
                                             std::size_t q, const Real n[3], Real overlap,
                                             const Real u[3], Real dt) {
    const Real s[3] = {c.shear[0][q], c.shear[1][q], c.shear[2][q]};
    const LawResult result = lawOf(constants, q, n, overlap, u, s, dt);
    Tangential out;
    for (int k = 0; k < 3; ++k) {
        out.force[k] = result.tangential[k];
        c.shear[k][q] = result.shear[k];
        c.force[k][q] = result.force[k];
    }
    return out;
}

// Entry p's normal n, overlap δ and relative velocity u at the contact, as the pair loop forms
// them.
struct Kinematics {
    Real n[3];
    Real overlap;
    Real u[3];
};
[[gnu::always_inline]] inline Kinematics kinematicsOf(const ContactBlock& b, std::size_t p,
                                                      Real radius_a, Real radius_b) {
    Kinematics k;
    const Real distance = std::sqrt(b.distance_squared[p]);
    const Real inverse = 1 / distance;
    for (int c = 0; c < 3; ++c)
        k.n[c] = b.separation[c][p] * inverse;
    k.overlap = (radius_a + radius_b) - distance;
    const Real arm_a = radius_a - 0.5 * k.overlap;
    const Real arm_b = radius_b - 0.5 * k.overlap;
    Real w[3];
    for (int c = 0; c < 3; ++c)
        w[c] = arm_a * b.omega_a[c][p] + arm_b * b.omega_b[c][p];
    k.u[0] = b.velocity_difference[0][p] - (w[1] * k.n[2] - w[2] * k.n[1]);
    k.u[1] = b.velocity_difference[1][p] - (w[2] * k.n[0] - w[0] * k.n[2]);
    k.u[2] = b.velocity_difference[2][p] - (w[0] * k.n[1] - w[1] * k.n[0]);
    return k;
}

// The lever n × F_t.
[[gnu::always_inline]] inline void leverOf(const Real n[3], const Real t[3], Real lever[3]) {
    lever[0] = n[1] * t[2] - n[2] * t[1];
    lever[1] = n[2] * t[0] - n[0] * t[2];
    lever[2] = n[0] * t[1] - n[1] * t[0];
}

// The pair block's loop; the radii are the entries' own or one pair for the whole block.
template <bool with_ratio, typename Constants, typename Radii>
[[gnu::always_inline]] inline void pairBlock(ContactBlock& b, const Constants& constants,
                                             const Radii& radii, std::size_t count, Real dt) {
    for (std::size_t p = 0; p < count; ++p) {
        const Real radius_a = radii.a(p);
        const Real radius_b = radii.b(p);
        const Kinematics k = kinematicsOf(b, p, radius_a, radius_b);
        const Real overlap = k.overlap;
        const Tangential tangential = law(b, constants, p, k.n, overlap, k.u, dt);
        Real lever[3];
        leverOf(k.n, tangential.force, lever);
        for (int c = 0; c < 3; ++c)
            b.lever[c][p] = lever[c];
        b.overlap[p] = overlap;
        if constexpr (with_ratio)
            b.overlap_ratio[p] = overlap / std::min(radius_a, radius_b);
    }
}

// hertzMindlinBlockInPlace on restrict-qualified columns, so that the loads and stores may be
// reordered.
[[gnu::always_inline]] inline Real inPlace(ContactBlock& __restrict b,
                                           const PairConstants& __restrict constants, Real radius_a,
                                           Real radius_b, Real* __restrict shear_x,
                                           Real* __restrict shear_y, Real* __restrict shear_z,
                                           std::size_t count, Real dt) {
    const SharedConstants shared{constants};
    // No column is another (the pair's state is the DEM's, the block the kernel's own).
#pragma GCC ivdep
    for (std::size_t q = 0; q < count; ++q) {
        const Kinematics kinematics = kinematicsOf(b, q, radius_a, radius_b);
        const Real overlap = kinematics.overlap;
        const Real s[3] = {shear_x[q], shear_y[q], shear_z[q]};
        const LawResult f = lawOf(shared, q, kinematics.n, overlap, kinematics.u, s, dt);
        Real lever[3];
        leverOf(kinematics.n, f.tangential, lever);
        // An entry apart was not filled (its lanes hold anything): its shear stays, its result
        // is zero.
        const bool touching = b.touching[q] != 0;
        shear_x[q] = touching ? f.shear[0] : s[0];
        shear_y[q] = touching ? f.shear[1] : s[1];
        shear_z[q] = touching ? f.shear[2] : s[2];
        for (int k = 0; k < 3; ++k) {
            b.force[k][q] = touching ? f.force[k] : 0;
            b.lever[k][q] = touching ? lever[k] : 0;
        }
        b.overlap[q] = touching ? overlap : 0;
    }
    // Apart from the loop, whose floating maximum kept it scalar: the bits of non-negative
    // doubles order as the numbers do.
    std::uint64_t largest = 0;
    for (std::size_t q = 0; q < count; ++q)
        largest = std::max(largest, std::bit_cast<std::uint64_t>(b.overlap[q]));
    return std::bit_cast<Real>(largest);
}

} // namespace

TUBEBED_VECTOR_CLONES
Real hertzMindlinBlockInPlace(ContactBlock& b, std::size_t count, Real dt,
                              const PairConstants& constants, Real radius_a, Real radius_b,
                              Real* const shear[3]) {
    return inPlace(b, constants, radius_a, radius_b, shear[0], shear[1], shear[2], count, dt);
}

TUBEBED_VECTOR_CLONES
void hertzMindlinBlock(ContactBlock& b, std::size_t count, Real dt) {
    struct Radii {
        const ContactBlock& block;
        Real a(std::size_t p) const { return block.radius_a[p]; }
        Real b(std::size_t p) const { return block.radius_b[p]; }
    };
    pairBlock<true>(b, ColumnConstants{b}, Radii{b}, count, dt);
}

TUBEBED_VECTOR_CLONES
void hertzMindlinBlock(ContactBlock& b, std::size_t count, Real dt, const PairConstants& constants,
                       Real radius_a, Real radius_b) {
    struct Radii {
        Real radius_a, radius_b;
        Real a(std::size_t) const { return radius_a; }
        Real b(std::size_t) const { return radius_b; }
    };
    pairBlock<false>(b, SharedConstants{constants}, Radii{radius_a, radius_b}, count, dt);
}

namespace {

// The wall block's loop; the constants and radii are the entries' own or one set for the block.
template <typename Constants, typename Radius>
[[gnu::always_inline]] inline void wallBlock(WallContactBlock& b, const Constants& constants,
                                             const Radius& radius, std::size_t count, Real dt) {
    for (std::size_t p = 0; p < count; ++p) {
        // Kinematics, as the wall loop forms them.
        const Real n[3] = {b.normal[0][p] / b.normal_length[p], b.normal[1][p] / b.normal_length[p],
                           b.normal[2][p] / b.normal_length[p]};
        const Real overlap = b.overlap[p];
        const Real arm = radius(p) - 0.5 * overlap;
        const Real o[3] = {b.omega[0][p], b.omega[1][p], b.omega[2][p]};
        const Real u[3] = {b.velocity[0][p] - arm * (o[1] * n[2] - o[2] * n[1]),
                           b.velocity[1][p] - arm * (o[2] * n[0] - o[0] * n[2]),
                           b.velocity[2][p] - arm * (o[0] * n[1] - o[1] * n[0])};
        const Tangential tangential = law(b, constants, p, n, overlap, u, dt);
        // −arm n × F_t, and |F| = √(F·F) as Eigen's norm() takes it.
        b.torque[0][p] = -arm * (n[1] * tangential.force[2] - n[2] * tangential.force[1]);
        b.torque[1][p] = -arm * (n[2] * tangential.force[0] - n[0] * tangential.force[2]);
        b.torque[2][p] = -arm * (n[0] * tangential.force[1] - n[1] * tangential.force[0]);
        b.force_magnitude[p] =
            std::sqrt((b.force[0][p] * b.force[0][p] + b.force[1][p] * b.force[1][p]) +
                      b.force[2][p] * b.force[2][p]);
    }
}

} // namespace

TUBEBED_VECTOR_CLONES
void hertzMindlinWallBlock(WallContactBlock& b, std::size_t count, Real dt) {
    const auto radius = [&b](std::size_t p) { return b.radius[p]; };
    wallBlock(b, ColumnConstants{b}, radius, count, dt);
}

TUBEBED_VECTOR_CLONES
void hertzMindlinWallBlock(WallContactBlock& b, std::size_t count, Real dt,
                           const PairConstants& constants, Real radius) {
    const auto shared_radius = [radius](std::size_t) { return radius; };
    wallBlock(b, SharedConstants{constants}, shared_radius, count, dt);
}

} // namespace tubebed::dem
