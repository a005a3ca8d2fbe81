#pragma once
// Heights of a settled binary bed, by the two definitions the peer LIGGGHTS analysis uses
// (jobs/bench/peers/liggghts_heights.py computes the same from dump files), D the tube diameter:
//   A (particle based): z_top = mean of (z_i + r_i) over the 5 % of all particles with the
//     highest z_i + r_i (at least one); z_int = the same over the lower-layer species only
//     (the top of the lower layer).
//   B (solid-fraction profile): spheres sliced exactly into slabs of 0.5 mm; z_top = centre of
//     the first slab above 1 D whose solid fraction is below half the mean over 1–2 D; z_int =
//     centre of the first slab where the upper-layer species holds more than half the solid.
//   solid fraction = total sphere volume / (π D²/4 · z_top,A).

#include "core/types.hpp"

#include <cstdint>
#include <span>
#include <string>

namespace tubebed::dem {

struct BedSphere {
    std::int32_t species = 1;
    Real z = 0;
    Real radius = 0;
};

struct BedHeights {
    Real top_a = 0;       // m
    Real interface_a = 0; // m
    Real top_b = 0;
    Real interface_b = 0;
    Real solid_fraction = 0; // below top_a
    Real bulk_fraction = 0;  // mean profile over 1–2 D

    std::string format(Real diameter) const; // heights over D
};

// lower_species: the species that forms the bottom layer (2 in the paper's initial bed).
BedHeights bedHeights(std::span<const BedSphere> spheres, Real tube_diameter,
                      std::int32_t lower_species = 2, Real slab = 0.5e-3);

} // namespace tubebed::dem
