#pragma once
// Neighbour search for the contact loop: linked cells (a uniform grid of bins at least one
// interaction range wide) produce a Verlet list of candidate pairs closer than r_i + r_j + skin.
// The list stays valid until some particle has moved more than half the skin since the build
// (then two particles can have closed the whole skin between them). The same range, with the
// skin, is the ghost distance the parallel module uses, so one rebuild criterion serves both.

#include "core/types.hpp"
#include "particles/store.hpp"

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace tubebed::particles {

// Uniform bins over a box: the counting-sort form of a linked-cell list.
class LinkedCells {
public:
    // Bins the first `count` positions; bins are at least min_bin_size wide.
    void build(std::span<const Vec3> positions, Real min_bin_size);

    std::array<int, 3> dims() const { return dims_; }
    int binOf(const Vec3& point) const;
    std::array<int, 3> binCoordinates(const Vec3& point) const;
    int binIndex(int ix, int iy, int iz) const { return (iz * dims_[1] + iy) * dims_[0] + ix; }
    // Indices of the points in one bin, ascending.
    std::span<const LocalIndex> bin(int index) const {
        return {items_.data() + start_[static_cast<std::size_t>(index)],
                items_.data() + start_[static_cast<std::size_t>(index) + 1]};
    }

private:
    Vec3 lo_ = Vec3::Zero();
    Real inverse_bin_size_ = 1;
    std::array<int, 3> dims_{1, 1, 1};
    std::vector<std::size_t> start_;
    std::vector<LocalIndex> items_;
};

class VerletList {
public:
    // Every pair (a, b), a < b, of store entries with |x_a - x_b| < r_a + r_b + skin and at
    // least one of them owned (ghost-ghost pairs belong to other ranks). Pairs come grouped by
    // the lower index, ascending, so that walking them touches memory in store order.
    void build(const ParticleStore& store, Real skin);

    std::span<const std::array<LocalIndex, 2>> pairs() const { return pairs_; }
    Real skin() const { return skin_; }
    // Largest displacement of an owned particle since the build (owned order must not change).
    Real maxDisplacement(const ParticleStore& store) const;
    // Every entry's position at the build, owned then ghosts.
    std::span<const Vec3> positionsAtBuild() const { return reference_positions_; }
    bool needsRebuild(const ParticleStore& store) const {
        return 2 * maxDisplacement(store) > skin_;
    }

private:
    Real skin_ = 0;
    std::vector<std::array<LocalIndex, 2>> pairs_;
    std::vector<Vec3> reference_positions_; // every entry at the build, owned then ghosts
    std::size_t num_owned_at_build_ = 0;
    LinkedCells cells_;
};

// Reorders the owned particles bin by bin (z slowest) so that neighbours sit close in memory.
// Only while there are no ghosts.
void sortOwnedByBin(ParticleStore& store, Real bin_size);

} // namespace tubebed::particles
