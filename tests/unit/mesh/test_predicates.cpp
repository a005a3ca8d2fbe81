// The exact orientation predicate against integer arithmetic on dyadic points (exact there),
// including collinear points and the near-degenerate cases where the plain formula fails.

#include "mesh/predicates.hpp"

#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <random>

using tubebed::mesh::orient2d;

namespace {

__extension__ typedef __int128 Int128;

constexpr double scale = 0x1p-40; // coordinates X·2^-40 are exact doubles for |X| < 2^53

int exactSign(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by, std::int64_t cx,
              std::int64_t cy) {
    const Int128 det = Int128(bx - ax) * (cy - ay) - Int128(by - ay) * (cx - ax);
    return det > 0 ? 1 : (det < 0 ? -1 : 0);
}

int dyadicOrient(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by,
                 std::int64_t cx, std::int64_t cy) {
    return orient2d(ax * scale, ay * scale, bx * scale, by * scale, cx * scale, cy * scale);
}

} // namespace

TEST(Orient2d, MatchesIntegerArithmeticOnRandomAndCollinearPoints) {
    std::mt19937_64 random(12345);
    std::uniform_int_distribution<std::int64_t> coordinate(-(std::int64_t(1) << 45), std::int64_t(1)
                                                                                         << 45);
    std::uniform_int_distribution<int> multiple(-3, 3);
    int collinear = 0;
    for (int trial = 0; trial < 200000; ++trial) {
        const std::int64_t ax = coordinate(random), ay = coordinate(random);
        const std::int64_t bx = coordinate(random), by = coordinate(random);
        std::int64_t cx = coordinate(random), cy = coordinate(random);
        if (trial % 2 == 0) { // on the line a–b, or one unit (2^-40) off it
            const int k = multiple(random);
            cx = ax + k * (bx - ax) + (trial % 4 == 0 ? 0 : 1);
            cy = ay + k * (by - ay);
        }
        const int expected = exactSign(ax, ay, bx, by, cx, cy);
        collinear += expected == 0;
        ASSERT_EQ(dyadicOrient(ax, ay, bx, by, cx, cy), expected) << "trial " << trial;
        ASSERT_EQ(dyadicOrient(bx, by, ax, ay, cx, cy), -expected) << "trial " << trial;
    }
    EXPECT_GT(collinear, 40000); // the degenerate case was really exercised
}

// Shewchuk's example: the plain formula gives wrong signs for points near the line y = x.
TEST(Orient2d, ExactNearTheLineThroughDistantPoints) {
    const double ulp = 0x1p-53; // spacing of doubles in [0.5, 1)
    for (int i = 0; i < 64; ++i) {
        for (int j = 0; j < 64; ++j) {
            const double x = 0.5 + i * ulp, y = 0.5 + j * ulp;
            const int expected = j > i ? 1 : (j < i ? -1 : 0); // sign of 12·(y − x)
            ASSERT_EQ(orient2d(12.0, 12.0, 24.0, 24.0, x, y), expected) << i << ", " << j;
        }
    }
}
