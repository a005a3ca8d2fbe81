// Bed heights by the particle (A) and solid-fraction profile (B) definitions.
#include "dem/bed_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <vector>

namespace tubebed::dem {

namespace {

Real meanOfTopFivePercent(std::vector<Real> v) {
    if (v.empty())
        return std::numeric_limits<Real>::quiet_NaN();
    std::sort(v.begin(), v.end(), std::greater<>());
    const auto n = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::lround(0.05 * static_cast<double>(v.size()))));
    Real sum = 0;
    for (std::size_t k = 0; k < n; ++k)
        sum += v[k];
    return sum / static_cast<Real>(n);
}

// Volume of a sphere (centre zc, radius r) between the planes z = a and z = b.
Real capVolume(Real zc, Real r, Real a, Real b) {
    a = std::max(a, zc - r);
    b = std::min(b, zc + r);
    if (b <= a)
        return 0;
    auto primitive = [&](Real z) {
        const Real u = z - zc;
        return constants::pi * (r * r * u - u * u * u / 3);
    };
    return primitive(b) - primitive(a);
}

} // namespace

BedHeights bedHeights(std::span<const BedSphere> spheres, Real tube_diameter,
                      std::int32_t lower_species, Real slab) {
    BedHeights h;
    const Real nan = std::numeric_limits<Real>::quiet_NaN();
    std::vector<Real> tops, lower_tops;
    Real volume = 0, highest = 0;
    for (const auto& s : spheres) {
        tops.push_back(s.z + s.radius);
        if (s.species == lower_species)
            lower_tops.push_back(s.z + s.radius);
        volume += 4.0 / 3.0 * constants::pi * s.radius * s.radius * s.radius;
        highest = std::max(highest, s.z + s.radius);
    }
    h.top_a = meanOfTopFivePercent(tops);
    h.interface_a = meanOfTopFivePercent(lower_tops);
    const Real area = constants::pi * tube_diameter * tube_diameter / 4;
    h.solid_fraction = volume / (area * h.top_a);

    const auto n = static_cast<std::size_t>(highest / slab) + 2;
    std::vector<Real> lower(n, 0), upper(n, 0);
    for (const auto& s : spheres) {
        const auto k0 = static_cast<std::size_t>(std::max<Real>(0, (s.z - s.radius) / slab));
        const auto k1 = std::min(n - 1, static_cast<std::size_t>((s.z + s.radius) / slab) + 1);
        for (std::size_t k = k0; k <= k1; ++k) {
            const Real v = capVolume(s.z, s.radius, static_cast<Real>(k) * slab,
                                     static_cast<Real>(k + 1) * slab);
            (s.species == lower_species ? lower : upper)[k] += v;
        }
    }
    const auto k_bulk_lo = static_cast<std::size_t>(tube_diameter / slab);
    const auto k_bulk_hi = std::min(n, static_cast<std::size_t>(2 * tube_diameter / slab));
    Real bulk = 0;
    for (std::size_t k = k_bulk_lo; k < k_bulk_hi; ++k)
        bulk += (lower[k] + upper[k]) / (area * slab);
    h.bulk_fraction = k_bulk_hi > k_bulk_lo ? bulk / static_cast<Real>(k_bulk_hi - k_bulk_lo) : nan;
    h.top_b = nan;
    for (std::size_t k = k_bulk_lo; k < n; ++k)
        if ((lower[k] + upper[k]) / (area * slab) < 0.5 * h.bulk_fraction) {
            h.top_b = (static_cast<Real>(k) + 0.5) * slab;
            break;
        }
    h.interface_b = nan;
    for (std::size_t k = 0; k < n; ++k)
        if (lower[k] + upper[k] > 0 && upper[k] / (lower[k] + upper[k]) > 0.5) {
            h.interface_b = (static_cast<Real>(k) + 0.5) * slab;
            break;
        }
    return h;
}

std::string BedHeights::format(Real diameter) const {
    std::ostringstream out;
    out.precision(3);
    out << std::fixed << "zA_top/D=" << top_a / diameter << " zA_int/D=" << interface_a / diameter
        << " zB_top/D=" << top_b / diameter << " zB_int/D=" << interface_b / diameter
        << " phi_bed=" << solid_fraction << " phi_bulk=" << bulk_fraction;
    return out.str();
}

} // namespace tubebed::dem
