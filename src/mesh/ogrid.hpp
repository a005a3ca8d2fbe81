#pragma once
// The O-grid ("butterfly") tube mesh: a square core block of core_cells × core_cells quads and
// four curved blocks of core_cells (tangential) × radial_cells (radial) quads out to the wall
// circle, extruded along z in uniform layers. The wall nodes lie on the circle, so the mesh wall
// is the regular inscribed polygon with 4·core_cells sides.

#include "core/types.hpp"
#include "mesh/mesh.hpp"

namespace tubebed::mesh {

struct OGridSpec {
    Real diameter = 0.0;
    Real length = 0.0;
    int core_cells = 0;
    int radial_cells = 0;
    int axial_layers = 0;
    Real radial_grading = 1.0; // size of the last (wall) radial cell over the first
    Real core_fraction = 0.4;  // half-width of the core square over the radius R = D/2
    // Blend of the core edges toward the circle through the core corners (0 = straight edges).
    // Bowing the edges outward opens the 45° angles of the curved blocks at the core corners.
    // 0.32 minimises the non-orthogonality of the stock meshes (tube-32k: 19.2° against 29.0°
    // with straight edges; tube-4k: 11.3° against 17.3°). The wall polygon does not depend on it.
    Real core_bow = 0.32;
};

// Throws InputError for a spec that cannot give a valid mesh.
Mesh buildOGrid(const OGridSpec& spec);

} // namespace tubebed::mesh
