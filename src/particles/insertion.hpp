#pragma once
// Random sequential insertion of spheres into a stretch of the tube: each sphere gets a
// uniformly random centre in its batch's z range and the tube's cross-section (kept a radius
// away from the wall and the range ends) and is rejected if it overlaps any sphere already
// placed. The generator is a fixed 64-bit one (xoshiro256**, seeded through splitmix64) with
// an explicit conversion to doubles, so a seed gives the same bed on every platform.

#include "core/types.hpp"

#include <cstdint>
#include <vector>

namespace tubebed::particles {

// Portable, reproducible random numbers.
class Xoshiro256 {
public:
    explicit Xoshiro256(std::uint64_t seed);
    std::uint64_t next();
    // Uniform in [0, 1) with 53 random bits.
    Real uniform() { return static_cast<Real>(next() >> 11) * 0x1.0p-53; }

private:
    std::uint64_t s_[4];
};

struct InsertionBatch {
    std::int32_t species = 1;
    int count = 0;
    Real radius = 0;
    Real z_min = 0; // range of the sphere's extent: centres lie in [z_min + r, z_max - r]
    Real z_max = 0;
};

struct PlacedSphere {
    std::int32_t species = 1;
    Real radius = 0;
    Vec3 centre = Vec3::Zero();
};

// Places the batches in order inside a tube of radius tube_radius (axis x = y = 0), avoiding
// each other and `existing`. Throws InputError naming the batch when max_attempts draws in a
// row fail to place a sphere (the range is too small for the count).
std::vector<PlacedSphere> insertRandom(const std::vector<InsertionBatch>& batches, Real tube_radius,
                                       std::uint64_t seed,
                                       const std::vector<PlacedSphere>& existing = {},
                                       int max_attempts = 100000);

// Height of a z range that holds `count` spheres of radius r at solid fraction `fraction` in
// the part of the tube their centres can reach (the recipe the peer LIGGGHTS runs use).
Real insertionHeight(int count, Real radius, Real tube_radius, Real fraction);

} // namespace tubebed::particles
