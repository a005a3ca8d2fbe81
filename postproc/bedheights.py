"""z_top and z_int: the bed-height definitions of the simulator (src/io/bed_heights.hpp),
in the same arithmetic, so monitor.csv and postproc give the same numbers to the last bit.

z_top: tops t_i = z_i + r_i sorted; k = min(ceil(N/100), N-1) strays allowed;
       z_top = the (k+1)-th highest top.
z_int: species 1 and 2 sorted by (z, species); the split after the k lowest costs the number
       of misplaced particles for a bottom species B; B = the species with the smaller least
       cost (ties: lower mean height, then species 2); z_int = mean split height
       (z_(k) + z_(k+1))/2 over every least-cost k (h(0) = z_(1), h(N) = z_(N)).
The reasoning behind them is in postproc/README.md.
"""

import math

import numpy as np

PARTICLES_PER_STRAY = 100


def bed_top(z, radius):
    tops = np.sort(np.asarray(z, dtype=np.float64) + np.asarray(radius, dtype=np.float64))
    n = tops.size
    if n == 0:
        return math.nan
    strays = min((n + PARTICLES_PER_STRAY - 1) // PARTICLES_PER_STRAY, n - 1)
    return float(tops[n - 1 - strays])


def _fit(z_sorted, species_sorted, bottom):
    n = z_sorted.size
    is_bottom = species_sorted == bottom
    bottom_total = int(is_bottom.sum())
    bottom_below = np.concatenate(([0], np.cumsum(is_bottom)))
    others_below = np.concatenate(([0], np.cumsum(~is_bottom)))
    cost = others_below + (bottom_total - bottom_below)
    least = int(cost.min())
    total = 0.0
    count = 0
    # Sequential sum in increasing k, as the C++ loop, so the result is the same double.
    for k in np.flatnonzero(cost == least):
        k = int(k)
        if k == 0:
            total += float(z_sorted[0])
        elif k == n:
            total += float(z_sorted[n - 1])
        else:
            total += (float(z_sorted[k - 1]) + float(z_sorted[k])) / 2
        count += 1
    return least, total / count


def _sequential_mean(values):
    total = 0.0
    for v in values:
        total += float(v)
    return total / len(values)


def layer_interface(z, species):
    z = np.asarray(z, dtype=np.float64)
    species = np.asarray(species)
    keep = (species == 1) | (species == 2)
    z, species = z[keep], species[keep]
    if not (species == 1).any() or not (species == 2).any():
        return math.nan
    order = np.lexsort((species, z))
    z_sorted, species_sorted = z[order], species[order]
    cost_1, height_1 = _fit(z_sorted, species_sorted, 1)
    cost_2, height_2 = _fit(z_sorted, species_sorted, 2)
    if cost_1 != cost_2:
        return height_1 if cost_1 < cost_2 else height_2
    mean_1 = _sequential_mean(z[species == 1])
    mean_2 = _sequential_mean(z[species == 2])
    return height_1 if mean_1 < mean_2 else height_2


def bed_heights(z, radius, species):
    """(z_top, z_int) of one snapshot; NaN where undefined."""
    return bed_top(z, radius), layer_interface(z, species)
