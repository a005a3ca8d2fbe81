#!/usr/bin/env python3
"""Bed heights of a dump (LIGGGHTS `custom id type x y z radius ...`, or tubebed's pack dump in
the same layout), by the definitions of src/dem/bed_metrics.hpp, D = 25.4 mm:
  A: z_top = mean of z+r over the top 5 % of all spheres; z_int = the same over species 2
  B: exact sphere slicing into 0.5 mm slabs; z_top = first slab above 1 D below half the mean
     solid fraction of 1-2 D; z_int = first slab where species 1 holds more than half the solid
  phi_bed = sphere volume / (pi D^2/4 z_top,A)."""
import math, sys
D = 0.0254
AREA = math.pi * D * D / 4

def spheres(path):
    lines = open(path).read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith('ITEM: ATOMS')) + 1
    for l in lines[start:]:
        f = l.split()
        if f:
            yield int(f[1]), float(f[4]), float(f[5])

def top_mean(values):
    values = sorted(values, reverse=True)
    n = max(1, int(math.floor(0.05 * len(values) + 0.5)))
    return sum(values[:n]) / n

def slab_volume(zc, r, lo, hi):
    lo, hi = max(lo, zc - r), min(hi, zc + r)
    if hi <= lo:
        return 0.0
    prim = lambda z: math.pi * (r * r * (z - zc) - (z - zc) ** 3 / 3)
    return prim(hi) - prim(lo)

def heights(path, dz=0.5e-3):
    s = list(spheres(path))
    top_a = top_mean([z + r for _, z, r in s])
    int_a = top_mean([z + r for t, z, r in s if t == 2])
    n = int(max(z + r for _, z, r in s) / dz) + 2
    lower, upper = [0.0] * n, [0.0] * n
    for t, z, r in s:
        for k in range(max(0, int((z - r) / dz)), min(n - 1, int((z + r) / dz) + 1) + 1):
            (lower if t == 2 else upper)[k] += slab_volume(z, r, k * dz, (k + 1) * dz)
    frac = [(lower[k] + upper[k]) / (AREA * dz) for k in range(n)]
    k0, k1 = int(D / dz), min(n, int(2 * D / dz))
    bulk = sum(frac[k0:k1]) / (k1 - k0)
    top_b = next(((k + 0.5) * dz for k in range(k0, n) if frac[k] < 0.5 * bulk), float('nan'))
    int_b = next(((k + 0.5) * dz for k in range(n)
                  if lower[k] + upper[k] > 0 and upper[k] / (lower[k] + upper[k]) > 0.5), float('nan'))
    volume = sum(4 / 3 * math.pi * r ** 3 for _, _, r in s)
    return dict(N=len(s), top_a=top_a / D, int_a=int_a / D, top_b=top_b / D, int_b=int_b / D,
                phi_bed=volume / (AREA * top_a), phi_bulk=bulk)

if __name__ == '__main__':
    for path in sys.argv[1:]:
        h = heights(path)
        print("N=%d zA_top/D=%.3f zA_int/D=%.3f zB_top/D=%.3f zB_int/D=%.3f phi_bed=%.3f phi_bulk=%.3f"
              % (h['N'], h['top_a'], h['int_a'], h['top_b'], h['int_b'], h['phi_bed'], h['phi_bulk']))
