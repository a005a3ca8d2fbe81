// The half kick and the drift (integration.hpp). Built with -ffp-contract=off: a fused
// multiply-add would round differently from the one-clone-fits-all code, and the trajectories
// must not depend on the CPU the loader finds.
#include "dem/integration.hpp"

#include "core/vector_clones.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>

namespace tubebed::dem {

namespace {

// An infinity or a NaN has every exponent bit set; an integer "or" of the test vectorizes,
// where a floating sum must keep its order.
constexpr std::uint64_t exponent_bits = 0x7ff0000000000000ULL;
constexpr std::uint64_t infinity_bits = exponent_bits;
constexpr std::uint64_t sign_bit = 0x8000000000000000ULL;
inline std::uint64_t notFinite(Real value) {
    return (std::bit_cast<std::uint64_t>(value) & exponent_bits) == exponent_bits ? 1 : 0;
}

// Chunk by chunk: each particle's factors spread over its 3 components first, then the flat
// update; both loops vectorize, where one loop over particles with 3 components did not.
template <bool check>
[[gnu::always_inline]] inline std::uint64_t kick(const KickColumns& c, std::size_t n,
                                                 Real half_dt) {
    constexpr std::size_t chunk = 64;
    alignas(64) Real linear[3 * chunk];  // ½Δt/m
    alignas(64) Real angular[3 * chunk]; // ½Δt/I
    alignas(64) Real drag[3 * chunk];    // 1/(1 + ½Δt β/m)
    std::uint64_t bad = 0;
    for (std::size_t first = 0; first < n; first += chunk) {
        const std::size_t m = std::min(chunk, n - first);
        const Real* __restrict beta = c.drag + first;
        const Real* __restrict im = c.inverse_mass + first;
        const Real* __restrict ii = c.inverse_inertia + first;
        // Without a drag in the chunk (every DEM-only run) the factor is 1 and its division and
        // product are left out: x · 1 is x, so the velocities are the same to the bit.
        std::uint64_t any_drag = 0;
        for (std::size_t i = 0; i < m; ++i)
            any_drag |= std::bit_cast<std::uint64_t>(beta[i]) & ~sign_bit;
        for (std::size_t i = 0; i < m; ++i) {
            const Real a = half_dt * im[i];
            const Real b = half_dt * ii[i];
            for (std::size_t d = 0; d < 3; ++d) {
                linear[3 * i + d] = a;
                angular[3 * i + d] = b;
            }
        }
        if (any_drag != 0)
            for (std::size_t i = 0; i < m; ++i) {
                // A semi-implicit drag −β v taken at the end of the half kick: stable for any
                // β dt/m (the explicit, held drag needs β Δt_f/m < 2).
                const Real damping = 1 / (1 + (half_dt * im[i]) * beta[i]);
                for (std::size_t d = 0; d < 3; ++d)
                    drag[3 * i + d] = damping;
            }
        Real* __restrict v = c.velocity + 3 * first;
        Real* __restrict w = c.omega + 3 * first;
        const Real* __restrict f = c.force + 3 * first;
        const Real* __restrict fe = c.external_force + 3 * first;
        const Real* __restrict t = c.torque + 3 * first;
        if (any_drag != 0)
            for (std::size_t k = 0; k < 3 * m; ++k) {
                v[k] = (v[k] + linear[k] * (f[k] + fe[k])) * drag[k];
                w[k] += angular[k] * t[k];
                if constexpr (check)
                    bad |= notFinite(v[k]) | notFinite(w[k]);
            }
        else
            for (std::size_t k = 0; k < 3 * m; ++k) {
                v[k] = v[k] + linear[k] * (f[k] + fe[k]);
                w[k] += angular[k] * t[k];
                if constexpr (check)
                    bad |= notFinite(v[k]) | notFinite(w[k]);
            }
    }
    return bad;
}

} // namespace

TUBEBED_VECTOR_CLONES
bool halfKick(const KickColumns& c, std::size_t n, Real half_dt) {
    return kick<true>(c, n, half_dt) == 0;
}

TUBEBED_VECTOR_CLONES
void halfKickUnchecked(const KickColumns& c, std::size_t n, Real half_dt) {
    kick<false>(c, n, half_dt);
}

TUBEBED_VECTOR_CLONES
void drift(Real* position, const Real* velocity, std::size_t count, Real dt) {
    Real* __restrict x = position;
    const Real* __restrict v = velocity;
    for (std::size_t k = 0; k < count; ++k)
        x[k] += dt * v[k];
}

TUBEBED_VECTOR_CLONES
void bodyForces(Real* force, Real* torque, const Real* weight, const Real* drag,
                const Real* velocity, std::size_t n) {
    Real* __restrict f = force;
    Real* __restrict t = torque;
    const Real* __restrict w = weight;
    const Real* __restrict b = drag;
    const Real* __restrict v = velocity;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < 3; ++k) {
            f[3 * i + k] = w[3 * i + k] - b[i] * v[3 * i + k];
            t[3 * i + k] = 0;
        }
}

TUBEBED_VECTOR_CLONES
Real largestDifference(const Real* a, const Real* b, std::size_t count) {
    // The bits of non-negative doubles order as the numbers do, and an integer maximum
    // vectorizes where a floating one must keep its order; a NaN's bits exceed +∞'s.
    const Real* __restrict x = a;
    const Real* __restrict y = b;
    std::uint64_t largest = 0;
    for (std::size_t k = 0; k < count; ++k)
        largest = std::max(largest, std::bit_cast<std::uint64_t>(x[k] - y[k]) & ~sign_bit);
    return largest > infinity_bits ? std::bit_cast<Real>(infinity_bits)
                                   : std::bit_cast<Real>(largest);
}

} // namespace tubebed::dem
