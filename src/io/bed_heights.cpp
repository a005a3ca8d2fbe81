// Bed top and layer interface heights (definitions in bed_heights.hpp).

#include "io/bed_heights.hpp"

#include "core/error.hpp"
#include "parallel/communicator.hpp"
#include "particles/store.hpp"

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

namespace tubebed::io {
namespace {

constexpr Real undefined = std::numeric_limits<Real>::quiet_NaN();

struct InterfaceFit {
    std::int64_t least_cost = 0;
    Real height = 0;
};

// Least number of misplaced particles with `bottom` as the bottom species, and the mean split
// height over the splits that reach it. sorted: (z, species) ascending.
InterfaceFit fitInterface(const std::vector<std::pair<Real, std::int32_t>>& sorted,
                          std::int32_t bottom) {
    const auto n = static_cast<std::int64_t>(sorted.size());
    std::int64_t bottom_total = 0;
    for (const auto& particle : sorted)
        bottom_total += particle.second == bottom ? 1 : 0;
    std::vector<std::int64_t> cost(static_cast<std::size_t>(n + 1));
    std::int64_t others_below = 0, bottom_below = 0;
    cost[0] = bottom_total;
    for (std::int64_t k = 1; k <= n; ++k) {
        if (sorted[static_cast<std::size_t>(k - 1)].second == bottom)
            ++bottom_below;
        else
            ++others_below;
        cost[static_cast<std::size_t>(k)] = others_below + (bottom_total - bottom_below);
    }
    InterfaceFit fit;
    fit.least_cost = *std::min_element(cost.begin(), cost.end());
    Real sum = 0;
    std::int64_t count = 0;
    for (std::int64_t k = 0; k <= n; ++k) {
        if (cost[static_cast<std::size_t>(k)] != fit.least_cost)
            continue;
        const Real below = sorted[static_cast<std::size_t>(std::max<std::int64_t>(k - 1, 0))].first;
        const Real above = sorted[static_cast<std::size_t>(std::min(k, n - 1))].first;
        sum += k == 0 ? above : (k == n ? below : (below + above) / 2);
        ++count;
    }
    fit.height = sum / static_cast<Real>(count);
    return fit;
}

} // namespace

Real bedTop(std::span<const Real> z, std::span<const Real> radius) {
    TUBEBED_ASSERT(z.size() == radius.size());
    const auto n = static_cast<std::int64_t>(z.size());
    if (n == 0)
        return undefined;
    std::vector<Real> tops(z.size());
    for (std::size_t i = 0; i < z.size(); ++i)
        tops[i] = z[i] + radius[i];
    std::sort(tops.begin(), tops.end());
    const std::int64_t strays =
        std::min((n + bed_top_particles_per_stray - 1) / bed_top_particles_per_stray, n - 1);
    return tops[static_cast<std::size_t>(n - 1 - strays)];
}

Real layerInterface(std::span<const Real> z, std::span<const std::int32_t> species) {
    TUBEBED_ASSERT(z.size() == species.size());
    std::vector<std::pair<Real, std::int32_t>> sorted;
    Real sum_1 = 0, sum_2 = 0;
    std::int64_t count_1 = 0, count_2 = 0;
    for (std::size_t i = 0; i < z.size(); ++i) {
        if (species[i] == 1) {
            sum_1 += z[i];
            ++count_1;
        } else if (species[i] == 2) {
            sum_2 += z[i];
            ++count_2;
        } else {
            continue;
        }
        sorted.emplace_back(z[i], species[i]);
    }
    if (count_1 == 0 || count_2 == 0)
        return undefined;
    std::sort(sorted.begin(), sorted.end());
    const InterfaceFit one_below = fitInterface(sorted, 1);
    const InterfaceFit two_below = fitInterface(sorted, 2);
    if (one_below.least_cost != two_below.least_cost)
        return one_below.least_cost < two_below.least_cost ? one_below.height : two_below.height;
    const Real mean_1 = sum_1 / static_cast<Real>(count_1);
    const Real mean_2 = sum_2 / static_cast<Real>(count_2);
    return mean_1 < mean_2 ? one_below.height : two_below.height;
}

BedHeights bedHeights(std::span<const Real> z, std::span<const Real> radius,
                      std::span<const std::int32_t> species) {
    return {bedTop(z, radius), layerInterface(z, species)};
}

BedHeights bedHeights(const parallel::Communicator& comm, const particles::ParticleStore& store) {
    const std::size_t n = store.numOwned();
    std::vector<double> z(n),
        radius(store.radius.begin(), store.radius.begin() + static_cast<std::ptrdiff_t>(n));
    std::vector<int> species(store.species.begin(),
                             store.species.begin() + static_cast<std::ptrdiff_t>(n));
    for (std::size_t i = 0; i < n; ++i)
        z[i] = store.position[i].z();
    const std::vector<double> all_z = comm.allgatherv(std::span<const double>(z));
    const std::vector<double> all_radius = comm.allgatherv(std::span<const double>(radius));
    const std::vector<int> all_species_int = comm.allgatherv(std::span<const int>(species));
    const std::vector<std::int32_t> all_species(all_species_int.begin(), all_species_int.end());
    return bedHeights(all_z, all_radius, all_species);
}

} // namespace tubebed::io
