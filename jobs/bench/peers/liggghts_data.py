#!/usr/bin/env python3
"""Writes a LIGGGHTS granular data file (id type diameter density x y z) from a tubebed or
LIGGGHTS dump, with COPIES copies of the bed stacked along z exactly as tubebed-dem-tool bench
stacks them (each copy 1 mm above the top of the one below). The box and the top wall end 1 cm above the
bed, so that LIGGGHTS's even z split cuts it in two. Prints that top.
Usage: liggghts_data.py DUMP COPIES OUT.data"""
import sys
dump, copies, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
lines = open(dump).read().splitlines()
start = next(i for i, l in enumerate(lines) if l.startswith('ITEM: ATOMS')) + 1
bed = [l.split() for l in lines[start:] if l.strip()]
bed = [(int(f[1]), float(f[2]), float(f[3]), float(f[4]), float(f[5])) for f in bed]
height = max(z + r for _, _, _, z, r in bed)
stride = height + 1e-3
top = copies * stride + 0.01  # box and top wall fitted to the bed, so a z split cuts it
density = {1: 3690.0, 2: 2760.0}
with open(out, 'w') as f:
    f.write('tubebed bed, %d copies\n\n%d atoms\n2 atom types\n\n' % (copies, copies * len(bed)))
    f.write('-0.0135 0.0135 xlo xhi\n-0.0135 0.0135 ylo yhi\n0 %.17g zlo zhi\n\nAtoms\n\n' % top)
    n = 0
    for k in range(copies):
        for t, x, y, z, r in bed:
            n += 1
            f.write('%d %d %.17g %.17g %.17g %.17g %.17g\n' % (n, t, 2 * r, density[t], x, y, z + k * stride))
print('%.17g' % top)
