// Dense packing (validation 4), the short version: case I (150 alumina + 150 aluminum) poured
// as the peer LIGGGHTS runs pour it (pack_scene.hpp: same regions, real moduli, Δt = 1e-6 s,
// buoyancy and the stand-in linear drag, 0.8 s of settling), one seed. The heights use the
// definitions of dem/bed_metrics.hpp, which jobs/bench/peers/liggghts_heights.py applies to
// the LIGGGHTS dumps. jobs/bench/dem.sh pack runs all four beds with three seeds.
//
// Reference: LIGGGHTS 3.8 on the same bed, seeds 0–2 (jobs/bench/peers/liggghts_pour.sh):
// z_top,A/D = 3.995, 3.993, 4.007; z_int,A/D = 1.383, 1.406, 1.382; φ_bed = 0.499, 0.499, 0.497
// Tolerance: 3 %, the 2 % goal for a three-seed mean plus 1 % for the scatter of a
// single seed (LIGGGHTS's own seeds span 0.4 % in z_top and 1.7 % in z_int).

#include "dem/bed_metrics.hpp"
#include "pack_scene.hpp"
#include "stack_beds.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

namespace tubebed {
namespace {

// The two definitions on a bed whose answers are known exactly: a column of 40 touching
// spheres (r = 1 mm, centres at 1, 3, …, 79 mm), the lower 20 of species 2, in a tube of
// D = 10 mm, slabs of 0.5 mm. A: the top 5 % (two) tops average 79 mm; the lower species' top 5 %
// (one) is 40 mm. Solid fraction: 40 spheres over π D²/4 · 79 mm. Bulk over 1–2 D: the window
// [10, 20) mm holds spheres 6–10 whole, 5 spheres over 10 mm of tube. B: every slab of the
// column holds at least a 0.5 mm cap (0.654 mm³) against half the bulk mean (0.524 mm³ a slab),
// so the top is the first empty slab, centred at 80.25 mm, and the interface the first slab
// above 40 mm, centred at 40.25 mm. Exact but for round-off (1e-12 m, 1e-12 relative).
TEST(DemBedHeights, AColumnOfTouchingSpheresHasItsExactHeights) {
    const Real r = 1e-3, d = 0.01;
    std::vector<dem::BedSphere> column;
    for (int k = 0; k < 40; ++k)
        column.push_back({k < 20 ? 2 : 1, (2 * k + 1) * r, r});
    const auto h = dem::bedHeights(column, d, 2, 0.5e-3);
    const Real sphere = 4.0 / 3.0 * constants::pi * r * r * r;
    const Real area = constants::pi * d * d / 4;
    EXPECT_NEAR(h.top_a, 0.079, 1e-12);
    EXPECT_NEAR(h.interface_a, 0.040, 1e-12);
    EXPECT_NEAR(h.solid_fraction / (40 * sphere / (area * 0.079)), 1, 1e-12);
    EXPECT_NEAR(h.bulk_fraction / (5 * sphere / (area * 0.010)), 1, 1e-12);
    EXPECT_NEAR(h.top_b, 0.08025, 1e-12);
    EXPECT_NEAR(h.interface_b, 0.04025, 1e-12);
}

TEST(DemPack, CaseIPourMatchesLiggghts) {
    const auto& c = testing::bedCase("I");
    const auto s = testing::packSettings(c, 1, 1.0, 1e-6);
    particles::ParticleStore store;
    dem::DemSystem::insertParticles(store, s, testing::pack_walls);
    dem::DemSystem dem(s, testing::pack_walls, store);
    dem.initialize();
    // The peer's 0.8 s, then on in 0.1 s stretches until settled (at most 0.8 s more): a pour is
    // chaotic, and another rounding (e.g. FMA) drew a bed still rearranging at 0.8 s.
    // Settled: LIGGGHTS ends its pour at ≤ 2e-13 J per particle; 1e-10 J is a bead of 0.4 mg
    // moving at 0.7 mm/s, far from any motion that would change the heights.
    constexpr Real rest_energy = 1e-10; // J per particle
    const auto energyPerParticle = [&] {
        return dem.kineticEnergy() / static_cast<Real>(store.numOwned());
    };
    const long steps = std::lround(c.settle_time / s.time_step);
    const long stretch = std::lround(0.1 / s.time_step);
    for (long n = 0; n < steps; ++n)
        dem.step();
    for (int extra = 0; extra < 8 && energyPerParticle() >= rest_energy; ++extra)
        for (long n = 0; n < stretch; ++n)
            dem.step();
    std::vector<dem::BedSphere> bed;
    for (std::size_t i = 0; i < store.numOwned(); ++i)
        bed.push_back({store.species[i], store.position[i].z(), store.radius[i]});
    const Real d = 0.0254;
    const auto h = dem::bedHeights(bed, d);
    const Real ke = energyPerParticle();
    std::printf("case I, seed 1: %s, kinetic energy per particle %.1e J\n", h.format(d).c_str(),
                ke);
    const Real top_ref = (3.995 + 3.993 + 4.007) / 3, int_ref = (1.383 + 1.406 + 1.382) / 3;
    const Real phi_ref = (0.499 + 0.499 + 0.497) / 3;
    EXPECT_NEAR(h.top_a / d / top_ref, 1, 0.03);
    EXPECT_NEAR(h.interface_a / d / int_ref, 1, 0.03);
    EXPECT_NEAR(h.solid_fraction / phi_ref, 1, 0.03);
    EXPECT_LT(ke, rest_energy);
}

// The DEM bench stacks copies of a settled bed so that each rests on the one below: two beads
// offset sideways by h touch when their centres are √((r₁ + r₂)² − h²) apart in height.
TEST(DemPackStack, RestingShiftOfTwoBeadsIsWhereTheyTouch) {
    const std::vector<particles::PlacedSphere> below{{1, 0.003, Vec3(0.001, 0, 0.01)}};
    const std::vector<particles::PlacedSphere> above{{2, 0.0024, Vec3(-0.002, 0.001, 0.004)}};
    const Real reach = 0.0054, h_squared = 0.003 * 0.003 + 0.001 * 0.001;
    EXPECT_NEAR(testing::restingShift(below, above),
                0.01 - 0.004 + std::sqrt(reach * reach - h_squared),
                1e-15); // a few roundings of millimetre values
    // Beads that cannot meet, side by side: the beds are stacked by their extents.
    const std::vector<particles::PlacedSphere> aside{{2, 0.0024, Vec3(0.0095, 0, 0.004)}};
    EXPECT_NEAR(testing::restingShift(below, aside), (0.01 + 0.003) - (0.004 - 0.0024), 1e-15);
}

// A random bed on a copy of itself at the resting shift: the closest pair of beads across the
// two copies just touches (gap 0 to rounding), and none overlaps.
TEST(DemPackStack, ARandomBedRestsOnItsCopyWithoutOverlap) {
    const auto bed = particles::insertRandom(
        {{1, 60, 0.003, 0.0, 0.06}, {2, 60, 0.0024, 0.06, 0.1}}, testing::pack_walls.radius, 7);
    ASSERT_EQ(bed.size(), 120u);
    const Real shift = testing::restingShift(bed, bed);
    Real closest = std::numeric_limits<Real>::infinity();
    for (const auto& b : bed)
        for (const auto& a : bed) {
            const Vec3 up = a.centre + Vec3(0, 0, shift);
            closest = std::min(closest, (up - b.centre).norm() - (a.radius + b.radius));
        }
    EXPECT_NEAR(closest, 0, 1e-15); // metres: the rounding of a 0.1 m height
    // The pruned search found the largest of all pairs: a brute force over every pair agrees.
    Real brute = -std::numeric_limits<Real>::infinity();
    for (const auto& b : bed)
        for (const auto& a : bed) {
            const Real reach = a.radius + b.radius;
            const Real h_squared =
                std::pow(a.centre.x() - b.centre.x(), 2) + std::pow(a.centre.y() - b.centre.y(), 2);
            if (h_squared < reach * reach)
                brute = std::max(brute, b.centre.z() - a.centre.z() +
                                            std::sqrt(reach * reach - h_squared));
        }
    EXPECT_EQ(shift, brute);
}

} // namespace
} // namespace tubebed
