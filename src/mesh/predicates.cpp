// Exact orientation sign: Shewchuk's stage-A error bound as the fast filter, then the exact
// sign of ax·by − ay·bx + bx·cy − by·cx + cx·ay − cy·ax from error-free products (fma) and a
// grow-expansion sum. This file is compiled with -ffp-contract=off: contracting the error-free
// transformations into fused operations would break them.

#include "mesh/predicates.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace tubebed::mesh {
namespace {

constexpr double unit_roundoff = 0x1p-53;
// Shewchuk (1997), "Adaptive precision floating-point arithmetic", ccwerrboundA.
constexpr double orient_filter_bound = (3.0 + 16.0 * unit_roundoff) * unit_roundoff;

// Knuth's TwoSum: a + b = sum + error exactly.
inline void twoSum(double a, double b, double& sum, double& error) {
    sum = a + b;
    const double b_virtual = sum - a;
    const double a_virtual = sum - b_virtual;
    error = (a - a_virtual) + (b - b_virtual);
}

int exactOrientSign(double ax, double ay, double bx, double by, double cx, double cy) {
    const std::array<std::array<double, 2>, 6> products = {
        {{ax, by}, {-ay, bx}, {bx, cy}, {-by, cx}, {cx, ay}, {-cy, ax}}};
    // Expansion: non-overlapping components of increasing magnitude whose sum is exact.
    std::array<double, 13> expansion{};
    std::size_t length = 0;
    const auto grow = [&](double value) {
        double carry = value;
        for (std::size_t i = 0; i < length; ++i) {
            double sum = 0.0, error = 0.0;
            twoSum(carry, expansion[i], sum, error);
            expansion[i] = error;
            carry = sum;
        }
        expansion[length++] = carry;
    };
    for (const auto& factors : products) {
        const double product = factors[0] * factors[1];
        const double product_error = std::fma(factors[0], factors[1], -product);
        grow(product_error);
        grow(product);
    }
    // The sign of a non-overlapping expansion is the sign of its largest non-zero component.
    for (std::size_t i = length; i-- > 0;) {
        if (expansion[i] > 0.0)
            return 1;
        if (expansion[i] < 0.0)
            return -1;
    }
    return 0;
}

} // namespace

int orient2d(double ax, double ay, double bx, double by, double cx, double cy) {
    const double det_left = (ax - cx) * (by - cy);
    const double det_right = (ay - cy) * (bx - cx);
    const double det = det_left - det_right;
    const double bound = orient_filter_bound * (std::abs(det_left) + std::abs(det_right));
    if (det > bound)
        return 1;
    if (-det > bound)
        return -1;
    return exactOrientSign(ax, ay, bx, by, cx, cy);
}

} // namespace tubebed::mesh
