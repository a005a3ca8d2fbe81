// Random sequential insertion (src/particles/insertion.hpp): the generator against the published
// algorithms, and the placed beds against what insertion promises (inside the tube a radius from
// its wall, inside each batch's z range, no two spheres overlapping, none on an existing one,
// uniform over the reachable cross-section, reproducible per seed), its refusal of a range too
// short for the count, and the height recipe against a hand-worked value.

#include "core/error.hpp"
#include "particles/insertion.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>
#include <string>
#include <vector>

namespace tubebed {
namespace {

using particles::InsertionBatch;
using particles::PlacedSphere;

TEST(Insertion, GeneratorFollowsXoshiro256StarStarSeededBySplitMix64) {
    // Expected words from a separate transcription of Blackman & Vigna's xoshiro256** and of
    // splitmix64 (whose first output for state 0, 0xe220a8397b1dcdaf, is the published one),
    // the four state words drawn from splitmix64 in order.
    particles::Xoshiro256 zero(0);
    EXPECT_EQ(zero.next(), 0x99ec5f36cb75f2b4ULL);
    EXPECT_EQ(zero.next(), 0xbf6e1f784956452aULL);
    EXPECT_EQ(zero.next(), 0x1a5f849d4933e6e0ULL);
    particles::Xoshiro256 answer(42);
    EXPECT_EQ(answer.next(), 0x15780b2e0c2ec716ULL);
    EXPECT_EQ(answer.next(), 0x6104d9866d113a7eULL);
    EXPECT_EQ(answer.next(), 0xae17533239e499a1ULL);
    // uniform(): the top 53 bits over 2^53, in [0, 1).
    particles::Xoshiro256 again(0);
    EXPECT_EQ(again.uniform(), static_cast<double>(0x99ec5f36cb75f2b4ULL >> 11) * 0x1.0p-53);
}

// The paper's two beads in its tube, both batches of case I, each over the height that holds it
// at a solid fraction of 0.25 (random sequential insertion jams near 0.38 in bulk).
const Real tube_radius = 0.0127;
std::vector<InsertionBatch> caseIBatches() {
    const Real h2 = particles::insertionHeight(150, 0.0024, tube_radius, 0.25);
    const Real h1 = particles::insertionHeight(150, 0.003, tube_radius, 0.25);
    return {{2, 150, 0.0024, 0.0, h2}, {1, 150, 0.003, h2, h2 + h1}};
}

TEST(Insertion, PlacesEveryBatchInsideTheTubeAndItsRangeWithoutOverlaps) {
    const auto batches = caseIBatches();
    const std::vector<PlacedSphere> placed = particles::insertRandom(batches, tube_radius, 7);
    ASSERT_EQ(placed.size(), 300u);
    std::size_t k = 0;
    for (const auto& batch : batches)
        for (int n = 0; n < batch.count; ++n, ++k) {
            const PlacedSphere& s = placed[k];
            EXPECT_EQ(s.species, batch.species);
            EXPECT_EQ(s.radius, batch.radius);
            // Exact bounds: the centres are drawn inside them, and nothing is rounded after.
            EXPECT_LE(std::hypot(s.centre.x(), s.centre.y()), tube_radius - s.radius) << k;
            EXPECT_GE(s.centre.z() - s.radius, batch.z_min) << k;
            EXPECT_LE(s.centre.z() + s.radius, batch.z_max) << k;
        }
    for (std::size_t i = 0; i < placed.size(); ++i)
        for (std::size_t j = i + 1; j < placed.size(); ++j)
            EXPECT_GE((placed[i].centre - placed[j].centre).norm(),
                      placed[i].radius + placed[j].radius)
                << i << " overlaps " << j;
}

TEST(Insertion, TheSameSeedGivesTheSameBedAndAnotherSeedAnother) {
    const auto a = particles::insertRandom(caseIBatches(), tube_radius, 7);
    const auto b = particles::insertRandom(caseIBatches(), tube_radius, 7);
    const auto c = particles::insertRandom(caseIBatches(), tube_radius, 8);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), c.size());
    std::size_t same_as_other_seed = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].centre, b[i].centre) << i;
        same_as_other_seed += a[i].centre == c[i].centre ? 1 : 0;
    }
    EXPECT_EQ(same_as_other_seed, 0u);
}

TEST(Insertion, AvoidsTheSpheresAlreadyThere) {
    // A second pour on top of a first one that reaches into its range.
    const auto first = particles::insertRandom({{2, 100, 0.0024, 0.0, 0.05}}, tube_radius, 3);
    const auto second =
        particles::insertRandom({{1, 100, 0.003, 0.03, 0.12}}, tube_radius, 4, first);
    ASSERT_EQ(second.size(), 100u);
    for (const auto& s : second)
        for (const auto& e : first)
            EXPECT_GE((s.centre - e.centre).norm(), s.radius + e.radius);
}

TEST(Insertion, CentresAreUniformOverTheReachableSection) {
    // A dilute bed (1 000 small spheres in 1 m, under 0.1 % solid), where overlaps reject almost
    // no draw: the centres' density is then uniform over the disc of radius R − r and over z.
    // Half of them lie within (R − r)/√2, and the mean z is the range's centre. The bounds are
    // five standard deviations of the binomial share, √(0.25/N), and of the mean of a uniform
    // z, L/√(12 N): a correct insertion fails them once in about 10^6 runs.
    const int count = 1000;
    const Real r = 0.001, z_min = 0, z_max = 1;
    const auto placed = particles::insertRandom({{1, count, r, z_min, z_max}}, tube_radius, 11);
    ASSERT_EQ(placed.size(), static_cast<std::size_t>(count));
    const Real reach = tube_radius - r;
    int inner = 0;
    Real z_sum = 0;
    for (const auto& s : placed) {
        inner += std::hypot(s.centre.x(), s.centre.y()) < reach / std::numbers::sqrt2 ? 1 : 0;
        z_sum += s.centre.z();
    }
    const Real share = static_cast<Real>(inner) / count;
    EXPECT_NEAR(share, 0.5, 5 * std::sqrt(0.25 / count));
    const Real span = (z_max - r) - (z_min + r);
    EXPECT_NEAR(z_sum / count, 0.5 * (z_min + z_max), 5 * span / std::sqrt(12.0 * count));
}

TEST(Insertion, ARangeTooShortForTheCountIsRefusedNamingTheBatch) {
    // 150 beads of 6 mm are 33 mm of solid in this tube: a 10 mm range cannot hold them.
    try {
        particles::insertRandom({{2, 10, 0.0024, 0.0, 0.06}, {1, 150, 0.003, 0.06, 0.07}},
                                tube_radius, 1, {}, 2000);
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("insertion batch 2 (species 1)"), std::string::npos) << what;
        EXPECT_NE(what.find("too short for the count"), std::string::npos) << what;
    }
    // A range shorter than one diameter, or a sphere wider than the tube, is refused at once.
    EXPECT_THROW(particles::insertRandom({{1, 1, 0.003, 0.0, 0.005}}, tube_radius, 1), InputError);
    EXPECT_THROW(particles::insertRandom({{1, 1, 0.013, 0.0, 0.1}}, tube_radius, 1), InputError);
}

TEST(Insertion, HeightHoldsTheCountAtTheGivenSolidFraction) {
    // 150 alumina beads (r = 3 mm) in the paper's tube at 0.33: solid 150 · 4/3 π (3 mm)³ =
    // 1.69646e-5 m³ over π (9.7 mm)² · 0.33 = 9.75457e-5 m² gives 0.173914 m (by hand).
    EXPECT_NEAR(particles::insertionHeight(150, 0.003, tube_radius, 0.33), 0.173914, 1e-6);
}

} // namespace
} // namespace tubebed
