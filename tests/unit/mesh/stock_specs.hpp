#pragma once
// The mesh specs the tests build: the two stock tubes (mesh/tube-4k.yaml, mesh/tube-32k.yaml)
// and a small graded one with an odd core and straight core edges.

#include "mesh/ogrid.hpp"

namespace tubebed::mesh::stock {

inline OGridSpec tube4k() {
    OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = 0.45;
    spec.core_cells = 4;
    spec.radial_cells = 4;
    spec.axial_layers = 50;
    return spec;
}

inline OGridSpec tube32k() {
    OGridSpec spec = tube4k();
    spec.core_cells = 8;
    spec.radial_cells = 8;
    spec.axial_layers = 100;
    return spec;
}

inline OGridSpec gradedTube() {
    OGridSpec spec = tube4k();
    spec.core_cells = 5;
    spec.radial_cells = 6;
    spec.axial_layers = 7;
    spec.radial_grading = 0.3; // cells shrink toward the wall
    spec.core_fraction = 0.5;
    spec.core_bow = 0.0;
    return spec;
}

} // namespace tubebed::mesh::stock
