#pragma once
// Stacking settled beds on top of each other in a longer tube (tubebed-dem-tool stack, the DEM
// bench's 50 000-bead bed): how far up a bed must go to rest on another without overlapping it.

#include "particles/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace tubebed::testing {

inline Real topOf(const std::vector<particles::PlacedSphere>& bed) {
    Real top = -std::numeric_limits<Real>::infinity();
    for (const auto& s : bed)
        top = std::max(top, s.centre.z() + s.radius);
    return top;
}

inline Real bottomOf(const std::vector<particles::PlacedSphere>& bed) {
    Real bottom = std::numeric_limits<Real>::infinity();
    for (const auto& s : bed)
        bottom = std::min(bottom, s.centre.z() - s.radius);
    return bottom;
}

// The lowest shift up at which bed `above` touches bed `below` without overlapping it: for each
// bead below and bead above closer horizontally than their radii's sum, the height at which the
// two just touch, and the largest of those. Beads sorted by height let the search stop where
// no pair can raise it. Beds with no such pair are stacked by their extents.
inline Real restingShift(std::vector<particles::PlacedSphere> below,
                         std::vector<particles::PlacedSphere> above) {
    if (below.empty() || above.empty())
        return 0;
    std::sort(below.begin(), below.end(),
              [](const auto& a, const auto& b) { return a.centre.z() > b.centre.z(); });
    std::sort(above.begin(), above.end(),
              [](const auto& a, const auto& b) { return a.centre.z() < b.centre.z(); });
    Real largest_radius = 0;
    for (const auto& s : below)
        largest_radius = std::max(largest_radius, s.radius);
    for (const auto& s : above)
        largest_radius = std::max(largest_radius, s.radius);
    const Real reach_bound = 2 * largest_radius;
    Real shift = -std::numeric_limits<Real>::infinity();
    for (const auto& b : below) {
        if (b.centre.z() - above.front().centre.z() + reach_bound <= shift)
            break;
        for (const auto& a : above) {
            if (b.centre.z() - a.centre.z() + reach_bound <= shift)
                break;
            const Real reach = b.radius + a.radius;
            const Real dx = b.centre.x() - a.centre.x();
            const Real dy = b.centre.y() - a.centre.y();
            const Real horizontal_squared = dx * dx + dy * dy;
            if (horizontal_squared < reach * reach)
                shift = std::max(shift, b.centre.z() - a.centre.z() +
                                            std::sqrt(reach * reach - horizontal_squared));
        }
    }
    if (shift == -std::numeric_limits<Real>::infinity())
        return topOf(below) - bottomOf(above);
    return shift;
}

} // namespace tubebed::testing
