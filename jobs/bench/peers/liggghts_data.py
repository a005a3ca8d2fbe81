#!/usr/bin/env python3
"""Writes a LIGGGHTS granular data file (id type diameter density x y z) from a tubebed or
LIGGGHTS dump: the bed tubebed-dem-tool bench runs, in a box whose top and top wall end 11 mm
above the bed, as tubebed's top wall does (a 0.45 m tube for the small beds: no bead reaches
either), so that LIGGGHTS's even z split cuts the bed in two; the box's x and y bounds are the
dump's (the tube's radius with 0.8 mm to spare). Prints that top and the tube's radius.
Usage: liggghts_data.py DUMP OUT.data"""
import sys
dump, out = sys.argv[1], sys.argv[2]
lines = open(dump).read().splitlines()
box = next(i for i, l in enumerate(lines) if l.startswith('ITEM: BOX BOUNDS')) + 1
lo, hi = (float(v) for v in lines[box].split()[:2])
radius = round(0.5 * (hi - lo) - 0.0008, 9)  # to the nm, as tubebed-dem-tool reads it
start = next(i for i, l in enumerate(lines) if l.startswith('ITEM: ATOMS')) + 1
bed = [l.split() for l in lines[start:] if l.strip()]
bed = [(int(f[1]), float(f[2]), float(f[3]), float(f[4]), float(f[5])) for f in bed]
top = max(z + r for _, _, _, z, r in bed) + 0.011
density = {1: 3690.0, 2: 2760.0}
with open(out, 'w') as f:
    f.write('tubebed bed\n\n%d atoms\n2 atom types\n\n' % len(bed))
    f.write('%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n0 %.17g zlo zhi\n\nAtoms\n\n'
            % (lo, hi, lo, hi, top))
    for n, (t, x, y, z, r) in enumerate(bed, start=1):
        f.write('%d %d %.17g %.17g %.17g %.17g %.17g\n' % (n, t, 2 * r, density[t], x, y, z))
print('%.17g %.17g' % (top, radius))
