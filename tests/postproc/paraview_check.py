"""Opens a run's particles.xdmf and fields.xdmf with ParaView's own XDMF3 reader (run with
pvbatch) and checks what a user would see: the time steps, the particle count (as points and
vertex cells), every particle column, spheres glyphed by radius, the cell count, and the range
of a field. Exit status 0 = pass; failures are printed.

pvbatch paraview_check.py FOLDER --particles N --cells C --times t0,t1,... \
    --radius-range LO,HI --eps-range LO,HI
(ranges at the first time step)."""

import argparse
import math
import os
import sys

from paraview.simple import Glyph, Xdmf3ReaderS  # noqa: E402 (pvbatch provides paraview)

PARTICLE_ARRAYS = ("id", "species", "radius", "position", "velocity", "omega", "force_fluid",
                   "force_contact")
FIELD_ARRAYS = {"eps": 1, "U": 3, "p": 1}

failures = []


def expect(condition, message):
    if not condition:
        failures.append(message)
        print("FAILED: " + message)


def close(a, b, tolerance=1e-12):
    return math.isclose(a, b, rel_tol=tolerance, abs_tol=tolerance)


def pair(text):
    lo, hi = (float(v) for v in text.split(","))
    return lo, hi


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("folder")
    parser.add_argument("--particles", type=int, required=True)
    parser.add_argument("--cells", type=int, required=True)
    parser.add_argument("--times", required=True)
    parser.add_argument("--radius-range", type=pair, required=True)
    parser.add_argument("--eps-range", type=pair, required=True)
    args = parser.parse_args()
    times = [float(t) for t in args.times.split(",")]

    particles = Xdmf3ReaderS(FileName=[os.path.join(args.folder, "particles.xdmf")])
    particles.UpdatePipelineInformation()
    listed = list(particles.TimestepValues)
    # Times are written with 17 digits: they read back exactly (up to the text conversion).
    expect(len(listed) == len(times) and all(close(a, b) for a, b in zip(listed, times)),
           f"particle time steps {listed}, expected {times}")
    for t in times:
        particles.UpdatePipeline(t)
        info = particles.GetDataInformation()
        expect(info.GetNumberOfPoints() == args.particles,
               f"t = {t}: {info.GetNumberOfPoints()} particles, expected {args.particles}")
        expect(info.GetNumberOfCells() == args.particles,
               f"t = {t}: {info.GetNumberOfCells()} vertex cells, expected {args.particles}")
    particles.UpdatePipeline(times[0])
    arrays = {a.Name: a for a in particles.PointData}
    for name in PARTICLE_ARRAYS:
        expect(name in arrays, f"particle column {name} missing (have {sorted(arrays)})")
    if "radius" in arrays:
        lo, hi = arrays["radius"].GetRange(0)
        expect(close(lo, args.radius_range[0]) and close(hi, args.radius_range[1]),
               f"radius range {lo, hi}, expected {args.radius_range}")
    glyphs = Glyph(Input=particles, GlyphType="Sphere")
    glyphs.OrientationArray = ["POINTS", "No orientation array"]
    glyphs.ScaleArray = ["POINTS", "radius"]
    glyphs.ScaleFactor = 2.0  # the sphere source has radius 0.5: scale by the diameter
    glyphs.GlyphMode = "All Points"
    glyphs.UpdatePipeline(times[0])
    bounds = glyphs.GetDataInformation().GetBounds()
    expect(glyphs.GetDataInformation().GetNumberOfPoints() > 0, "no sphere glyphs")
    print(f"particles: {args.particles} points at {len(listed)} time steps, glyph bounds {bounds}")

    fields = Xdmf3ReaderS(FileName=[os.path.join(args.folder, "fields.xdmf")])
    fields.UpdatePipelineInformation()
    listed = list(fields.TimestepValues)
    expect(len(listed) == len(times) and all(close(a, b) for a, b in zip(listed, times)),
           f"field time steps {listed}, expected {times}")
    fields.UpdatePipeline(times[0])
    info = fields.GetDataInformation()
    expect(info.GetNumberOfCells() == args.cells,
           f"{info.GetNumberOfCells()} cells, expected {args.cells}")
    arrays = {a.Name: a for a in fields.CellData}
    for name, components in FIELD_ARRAYS.items():
        expect(name in arrays and arrays[name].GetNumberOfComponents() == components,
               f"cell field {name} with {components} component(s) missing (have {sorted(arrays)})")
    if "eps" in arrays:
        lo, hi = arrays["eps"].GetRange(0)
        expect(close(lo, args.eps_range[0]) and close(hi, args.eps_range[1]),
               f"eps range {lo, hi}, expected {args.eps_range}")
    print(f"fields: {info.GetNumberOfCells()} hexahedra at {len(listed)} time steps")
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("ParaView reads particles.xdmf and fields.xdmf as expected")
    return 0


if __name__ == "__main__":
    sys.exit(main())
