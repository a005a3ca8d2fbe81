"""The settling study's table (jobs/settling-study/run.sh): one row per finished point, the bed
at rest (the flow stage's first snapshot) against the experiment (Cúñez & Franklin 2020,
Table 3). z_top and z_int as everywhere in tubebed (postproc/bedheights.py); "misplaced": the
beads on the wrong side of z_int (its least cost), which a sharp interface keeps near zero;
solid fractions: each layer's bead volume over the tube section times its height (aluminum
below z_int, alumina between z_int and z_top).

Usage: tabulate.py STUDY_DIR   (Markdown on standard output)
"""

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from postproc import bedheights, scene  # noqa: E402
from postproc.runio import Run  # noqa: E402


def misplaced(z, species):
    order = np.lexsort((species, z))
    z_sorted, species_sorted = z[order], species[order]
    return min(bedheights._fit(z_sorted, species_sorted, b)[0] for b in (1, 2))


def row(folder, reference):
    run = Run(folder)
    particles = run.particles()
    # The bed at rest: the last snapshot at or before the flow starts (the settled bed).
    before = np.flatnonzero(particles.times <= run.flow_start() + 1e-12)
    snapshot = int(before[-1]) if before.size else 0
    z = particles.position[snapshot, :, 2]
    present = np.isfinite(z)
    z, radius, species = z[present], particles.radius[present], particles.species[present]
    diameter = run.tube_diameter()
    z_top, z_int = bedheights.bed_heights(z, radius, species)
    area = math.pi * diameter ** 2 / 4
    volume = 4 / 3 * math.pi * radius ** 3
    fraction_2 = volume[species == 2].sum() / (area * z_int)
    fraction_1 = volume[species == 1].sum() / (area * (z_top - z_int))
    counts = run.species_counts()
    bed = scene.case_name(counts)
    expected = reference.get(bed)
    return {
        "name": os.path.basename(folder.rstrip("/")),
        "bed": bed,
        "z_top": z_top / diameter,
        "z_int": z_int / diameter,
        "misplaced": misplaced(z, species),
        "fraction_1": fraction_1,
        "fraction_2": fraction_2,
        "d_top": (z_top / diameter / expected[0] - 1) if expected else math.nan,
        "d_int": (z_int / diameter / expected[1] - 1) if expected else math.nan,
    }


def main(study):
    reference = {r["case"]: (r["z_top_ini"], r["z_int_ini"]) for r in scene.read_reference()}
    rows = []
    for name in sorted(os.listdir(study)):
        folder = os.path.join(study, name)
        if os.path.isfile(os.path.join(folder, "DONE")):
            rows.append(row(folder, reference))
    print("| point | bed | z_top,ini/D | z_int,ini/D | misplaced beads | alumina layer solid "
          "fraction | aluminum layer solid fraction |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['name']} | {r['bed']} | {r['z_top']:.3f} ({100 * r['d_top']:+.1f} %) | "
              f"{r['z_int']:.3f} ({100 * r['d_int']:+.1f} %) | {r['misplaced']} | "
              f"{r['fraction_1']:.3f} | {r['fraction_2']:.3f} |")
    print()
    print(f"Experiment at rest (Table 3): "
          + ", ".join(f"{bed} {top}/{interface}" for bed, (top, interface) in
                      sorted(reference.items())))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
