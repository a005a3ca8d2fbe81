#pragma once
// Equal-volume pieces of the unit ball, one representative point per piece, for depositing a
// sphere's volume into the cells it overlaps (each cell gets V/N per point it contains, as
// CFDEM's "divided" model does with 29 points; here the layout is a parameter). The ball is cut
// into `shells` spherical shells of equal volume, each shell into `bands` polar bands of equal
// area (equal steps of cos θ) and each band into `sectors` azimuthal sectors; the point of a
// piece sits at its volume-median radius, mid cos θ and mid azimuth. Consecutive shells are
// rotated by half a sector so the points do not line up radially.

#include "core/types.hpp"

#include <vector>

namespace tubebed::coupling {

struct SphereQuadratureSpec {
    int shells = 3;
    int bands = 4;
    int sectors = 8;
};

// Points in the unit ball (|p| < 1), shells·bands·sectors of them, each standing for the same
// volume. Throws InputError unless every count is ≥ 1.
std::vector<Vec3> sphereQuadrature(const SphereQuadratureSpec& spec);

} // namespace tubebed::coupling
