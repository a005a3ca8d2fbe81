#pragma once
// The two heights the bed is measured by (Cúñez & Franklin 2020, Table 3): the top of the bed
// z_top and the interface between the two layers z_int. One definition, used by monitor.csv
// and, in the same arithmetic, by postproc (postproc/heights.py; the reasoning is in
// postproc/README.md). Both use only particle centres, radii and species, are exact order
// statistics (no binning, no fitted parameter) and ignore a few stray particles:
//
// z_top: the tops t_i = z_i + r_i sorted ascending; with k = min(ceil(N/100), N - 1) strays
//   allowed, z_top = the (k+1)-th highest top, t_(N-k) (1-based). So up to 1 % of the
//   particles may fly above the bed without moving it.
// z_int: the particles of species 1 and 2 sorted by (z, species); a split after the k lowest
//   (k = 0..N) puts them "below". For a choice of bottom species B, the cost of split k is the
//   number of non-B particles below plus B particles above it (the misplaced particles). B is
//   the species with the smaller least cost (ties: the lower mean height, then species 2, the
//   starting bottom layer). z_int is the mean of the split heights h(k) over every k of least
//   cost, h(k) = (z_(k) + z_(k+1)) / 2 between the k-th and (k+1)-th centres (h(0) = z_(1),
//   h(N) = z_(N)). For a sharp interface this is the midpoint between the highest centre of the
//   bottom layer and the lowest centre of the top one; misplaced particles only count one each.
// Either is NaN when undefined (no particles; z_int also when species 1 or 2 is absent).

#include "core/types.hpp"

#include <cstdint>
#include <span>

namespace tubebed::parallel {
class Communicator;
}
namespace tubebed::particles {
class ParticleStore;
}

namespace tubebed::io {

// One particle per started hundred may be above z_top: k = ceil(N / 100), in integers.
inline constexpr std::int64_t bed_top_particles_per_stray = 100;

struct BedHeights {
    Real z_top = 0;
    Real z_int = 0;
};

Real bedTop(std::span<const Real> z, std::span<const Real> radius);
Real layerInterface(std::span<const Real> z, std::span<const std::int32_t> species);
BedHeights bedHeights(std::span<const Real> z, std::span<const Real> radius,
                      std::span<const std::int32_t> species);

// Collective: the heights of the owned particles of every rank (gathered; the same on all).
BedHeights bedHeights(const parallel::Communicator& comm, const particles::ParticleStore& store);

} // namespace tubebed::io
