// Random sequential insertion with a hash grid for the overlap test.
#include "particles/insertion.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <unordered_map>

namespace tubebed::particles {

namespace {

std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
}

// Placed spheres binned by their centre in cubes of the largest diameter.
class SphereHash {
public:
    explicit SphereHash(Real bin) : bin_(bin) {}
    void add(const PlacedSphere& s, std::size_t index) { bins_[key(s.centre)].push_back(index); }
    bool overlaps(const Vec3& c, Real r, const std::vector<PlacedSphere>& all) const {
        const auto k = coords(c);
        for (long dz = -1; dz <= 1; ++dz)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dx = -1; dx <= 1; ++dx) {
                    const auto it = bins_.find(pack(k[0] + dx, k[1] + dy, k[2] + dz));
                    if (it == bins_.end())
                        continue;
                    for (std::size_t j : it->second) {
                        const Real touch = r + all[j].radius;
                        if ((all[j].centre - c).squaredNorm() < touch * touch)
                            return true;
                    }
                }
        return false;
    }

private:
    std::array<long, 3> coords(const Vec3& c) const {
        return {static_cast<long>(std::floor(c.x() / bin_)),
                static_cast<long>(std::floor(c.y() / bin_)),
                static_cast<long>(std::floor(c.z() / bin_))};
    }
    static std::uint64_t pack(long x, long y, long z) {
        const auto u = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1fffff; };
        return (u(z) << 42) | (u(y) << 21) | u(x);
    }
    std::uint64_t key(const Vec3& c) const {
        const auto k = coords(c);
        return pack(k[0], k[1], k[2]);
    }
    Real bin_;
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> bins_;
};

} // namespace

Xoshiro256::Xoshiro256(std::uint64_t seed) {
    std::uint64_t state = seed;
    for (auto& word : s_)
        word = splitmix64(state);
}

std::uint64_t Xoshiro256::next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
}

std::vector<PlacedSphere> insertRandom(const std::vector<InsertionBatch>& batches, Real tube_radius,
                                       std::uint64_t seed,
                                       const std::vector<PlacedSphere>& existing,
                                       int max_attempts) {
    Real largest = 0;
    for (const auto& s : existing)
        largest = std::max(largest, s.radius);
    for (const auto& b : batches)
        largest = std::max(largest, b.radius);
    std::vector<PlacedSphere> all = existing;
    SphereHash hash(std::max(2 * largest, Real(1e-9)));
    for (std::size_t i = 0; i < all.size(); ++i)
        hash.add(all[i], i);
    Xoshiro256 rng(seed);
    std::vector<PlacedSphere> placed;
    for (std::size_t b = 0; b < batches.size(); ++b) {
        const auto& batch = batches[b];
        const Real reach = tube_radius - batch.radius; // centres stay a radius from the wall
        const Real z_lo = batch.z_min + batch.radius;
        const Real z_hi = batch.z_max - batch.radius;
        if (batch.count > 0 && (reach <= 0 || z_hi < z_lo || batch.radius <= 0)) {
            std::ostringstream msg;
            msg << "insertion batch " << b + 1 << " (species " << batch.species
                << "): spheres of radius " << batch.radius << " m do not fit in z range ["
                << batch.z_min << ", " << batch.z_max << "] m of a tube of radius " << tube_radius;
            throw InputError(msg.str());
        }
        for (int k = 0; k < batch.count; ++k) {
            int attempt = 0;
            for (;; ++attempt) {
                if (attempt == max_attempts) {
                    std::ostringstream msg;
                    msg << "insertion batch " << b + 1 << " (species " << batch.species
                        << "): could not place sphere " << k + 1 << " of " << batch.count << " in "
                        << max_attempts << " attempts; the z range [" << batch.z_min << ", "
                        << batch.z_max << "] m is too short for the count";
                    throw InputError(msg.str());
                }
                // Uniform in the disc by rejection from its bounding square.
                const Real x = (2 * rng.uniform() - 1) * reach;
                const Real y = (2 * rng.uniform() - 1) * reach;
                const Real z = z_lo + rng.uniform() * (z_hi - z_lo);
                if (x * x + y * y > reach * reach)
                    continue;
                const Vec3 c(x, y, z);
                if (hash.overlaps(c, batch.radius, all))
                    continue;
                PlacedSphere s{batch.species, batch.radius, c};
                hash.add(s, all.size());
                all.push_back(s);
                placed.push_back(s);
                break;
            }
        }
    }
    return placed;
}

Real insertionHeight(int count, Real radius, Real tube_radius, Real fraction) {
    const Real reach = tube_radius - radius;
    return count * (4.0 / 3.0) * constants::pi * radius * radius * radius /
           (constants::pi * reach * reach * fraction);
}

} // namespace tubebed::particles
