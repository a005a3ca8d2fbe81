// Linked cells and the Verlet pair list.
#include "particles/neighbours.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace tubebed::particles {

void LinkedCells::build(std::span<const Vec3> positions, Real min_bin_size) {
    TUBEBED_ASSERT(min_bin_size > 0);
    Vec3 lo = Vec3::Constant(0);
    Vec3 hi = Vec3::Constant(0);
    if (!positions.empty()) {
        lo = positions[0];
        hi = positions[0];
        for (const Vec3& x : positions) {
            lo = lo.cwiseMin(x);
            hi = hi.cwiseMax(x);
        }
    }
    lo_ = lo;
    inverse_bin_size_ = 1 / min_bin_size;
    // Bins no smaller than min_bin_size; a runaway particle cannot make the grid huge because
    // the count per axis is capped (the list stays correct, bins just grow).
    constexpr long max_bins_per_axis = 1 << 16;
    const Real largest_extent = (hi - lo).maxCoeff();
    if (largest_extent * inverse_bin_size_ > static_cast<Real>(max_bins_per_axis))
        inverse_bin_size_ = static_cast<Real>(max_bins_per_axis) / largest_extent;
    for (int d = 0; d < 3; ++d)
        dims_[static_cast<std::size_t>(d)] =
            1 + static_cast<int>(std::floor((hi[d] - lo[d]) * inverse_bin_size_));
    const std::size_t num_bins = static_cast<std::size_t>(dims_[0]) *
                                 static_cast<std::size_t>(dims_[1]) *
                                 static_cast<std::size_t>(dims_[2]);
    start_.assign(num_bins + 1, 0);
    std::vector<int> bin_of(positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
        bin_of[i] = binOf(positions[i]);
        ++start_[static_cast<std::size_t>(bin_of[i]) + 1];
    }
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    items_.resize(positions.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < positions.size(); ++i)
        items_[fill[static_cast<std::size_t>(bin_of[i])]++] = static_cast<LocalIndex>(i);
}

std::array<int, 3> LinkedCells::binCoordinates(const Vec3& point) const {
    std::array<int, 3> c{};
    for (int d = 0; d < 3; ++d) {
        const int k = static_cast<int>(std::floor((point[d] - lo_[d]) * inverse_bin_size_));
        c[static_cast<std::size_t>(d)] = std::clamp(k, 0, dims_[static_cast<std::size_t>(d)] - 1);
    }
    return c;
}

int LinkedCells::binOf(const Vec3& point) const {
    const auto c = binCoordinates(point);
    return binIndex(c[0], c[1], c[2]);
}

void VerletList::build(const ParticleStore& store, Real skin) {
    TUBEBED_ASSERT(skin > 0);
    skin_ = skin;
    pairs_.clear();
    const std::size_t n = store.size();
    const std::size_t num_owned = store.numOwned();
    reference_positions_.assign(store.position.begin(), store.position.end());
    num_owned_at_build_ = num_owned;
    if (n == 0)
        return;
    const Real largest_radius = *std::max_element(store.radius.begin(), store.radius.end());
    cells_.build(store.position, 2 * largest_radius + skin);
    const auto dims = cells_.dims();
    for (std::size_t a = 0; a < n; ++a) {
        const Vec3& xa = store.position[a];
        const Real reach_a = store.radius[a] + skin;
        const bool a_owned = a < num_owned;
        const auto c = cells_.binCoordinates(xa);
        for (int iz = std::max(0, c[2] - 1); iz <= std::min(dims[2] - 1, c[2] + 1); ++iz)
            for (int iy = std::max(0, c[1] - 1); iy <= std::min(dims[1] - 1, c[1] + 1); ++iy)
                for (int ix = std::max(0, c[0] - 1); ix <= std::min(dims[0] - 1, c[0] + 1); ++ix)
                    for (LocalIndex b : cells_.bin(cells_.binIndex(ix, iy, iz))) {
                        const auto bu = static_cast<std::size_t>(b);
                        if (bu <= a || (!a_owned && bu >= num_owned))
                            continue;
                        const Real range = reach_a + store.radius[bu];
                        if ((store.position[bu] - xa).squaredNorm() < range * range)
                            pairs_.push_back({static_cast<LocalIndex>(a), b});
                    }
    }
    // Bins are visited out of order for one a; sorting makes the list independent of binning.
    std::sort(pairs_.begin(), pairs_.end());
}

Real VerletList::maxDisplacement(const ParticleStore& store) const {
    TUBEBED_ASSERT(store.numOwned() == num_owned_at_build_);
    const Real* __restrict x = store.position.data()->data();
    const Real* __restrict x0 = reference_positions_.data()->data();
    Real largest_squared = 0;
    for (std::size_t i = 0; i < num_owned_at_build_; ++i) {
        const Real dx = x[3 * i] - x0[3 * i];
        const Real dy = x[3 * i + 1] - x0[3 * i + 1];
        const Real dz = x[3 * i + 2] - x0[3 * i + 2];
        largest_squared = std::max(largest_squared, dx * dx + dy * dy + dz * dz);
    }
    return std::sqrt(largest_squared);
}

void sortOwnedByBin(ParticleStore& store, Real bin_size) {
    if (store.numGhosts() != 0)
        throw InternalError("sortOwnedByBin called while ghosts are present");
    const std::size_t n = store.numOwned();
    LinkedCells cells;
    cells.build(std::span<const Vec3>(store.position.data(), n), bin_size);
    std::vector<LocalIndex> order;
    order.reserve(n);
    const auto dims = cells.dims();
    for (int b = 0; b < dims[0] * dims[1] * dims[2]; ++b)
        for (LocalIndex i : cells.bin(b))
            order.push_back(i);
    store.permuteOwned(order);
}

} // namespace tubebed::particles
