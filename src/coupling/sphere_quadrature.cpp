// Equal-volume points of the unit ball (see sphere_quadrature.hpp).

#include "coupling/sphere_quadrature.hpp"

#include "core/error.hpp"

#include <cmath>
#include <string>

namespace tubebed::coupling {

std::vector<Vec3> sphereQuadrature(const SphereQuadratureSpec& spec) {
    if (spec.shells < 1 || spec.bands < 1 || spec.sectors < 1)
        throw InputError("sphere quadrature: shells, bands and sectors must be ≥ 1, got " +
                         std::to_string(spec.shells) + ", " + std::to_string(spec.bands) + ", " +
                         std::to_string(spec.sectors));
    std::vector<Vec3> points;
    points.reserve(static_cast<std::size_t>(spec.shells * spec.bands * spec.sectors));
    for (int s = 0; s < spec.shells; ++s) {
        // Shell s spans r³ ∈ [s/n, (s+1)/n]; its volume-median radius halves that range.
        const Real radius = std::cbrt((s + 0.5) / spec.shells);
        const Real twist = 0.5 * (s % 2);
        for (int b = 0; b < spec.bands; ++b) {
            const Real cos_theta = 1 - 2 * (b + 0.5) / spec.bands;
            const Real sin_theta = std::sqrt(1 - cos_theta * cos_theta);
            for (int k = 0; k < spec.sectors; ++k) {
                const Real phi = 2 * constants::pi * (k + 0.5 + twist) / spec.sectors;
                points.emplace_back(radius * sin_theta * std::cos(phi),
                                    radius * sin_theta * std::sin(phi), radius * cos_theta);
            }
        }
    }
    return points;
}

} // namespace tubebed::coupling
