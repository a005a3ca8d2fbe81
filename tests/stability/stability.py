#!/usr/bin/env python3
"""The stability suite: drives each numerical method of tubebed to and past its limit.

    stability.py run OUT_DIR [--subset ci|full] [--series NAME ...] [--tubebed PATH] [--fresh]
    stability.py list [--subset ci|full] [--series NAME ...]

Every point of a series is one short run of a case generated from tests/stability/cases/
(written to OUT_DIR/cases/, run into OUT_DIR/runs/) and is classified as

- stable: the run ended with status 0 and its result is physical; `error` is its relative
  error against the converged value (an analytic value, or the finest point of its method);
- detected: the run stopped with status 3 and a diagnosis; `guard` names the check that fired;
- silent: status 0 but the output holds NaN/inf or is physically impossible (energy gained in
  a collision, a particle outside the tube, ε outside (0, 1], absurd velocities, a result off by
  more than a factor FACTOR), or the run ended otherwise without a diagnosis.

Each point is appended to OUT_DIR/results.csv as soon as it is done; points already there are
skipped, so an interrupted map resumes (--fresh starts OUT_DIR over: ctest uses it, so that
a new binary is never judged by an old binary's results). The exit status is 1 if any point is silent or, for
the ci subset, if a point misses its expected outcome (or its error bound). The series:

  dem_step        one bead dropped onto the bottom wall at 1 m/s, DEM step 2-100 % of the
                  Hertz contact time, at the real and at a softened Young's modulus: restitution
  fluid_courant   the empty tube at 0.137 m/s, inlet Courant number 0.05-10, three convection
                  schemes: pressure drop at t = 1.37 s
  void_fraction   a 40-bead coupled bed, cell size / bead diameter 0.2-2, the three void
                  fraction models: pressure drop against the buoyant weight of the bed
  coupling        one 0.2 mm bead settling in still water, fluid step / response time 0.1-5,
                  density ratios 1.1-8, drag and virtual-mass treatments, one- and two-way:
                  settling speed against the terminal velocity of the drag law

The binary: --tubebed, else ${TUBEBED_BIN}, else build/bin/tubebed of the repository.
"""

import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, ROOT)

from postproc import caseyaml, geometry, runio  # noqa: E402

CASES = os.path.join(HERE, "cases")
COLUMNS = ("series", "method", "parameter", "value", "outcome", "guard", "error",
           "wall_seconds", "detail")
SERIES = ("dem_step", "fluid_courant", "void_fraction", "coupling")

# A result more than this factor away from its reference is wrong, not merely inaccurate.
FACTOR = 2.0
# Longest run of any point (s of wall time); the longest full-map point takes about 50 s.
RUN_TIMEOUT = 300
G = 9.81

# The diagnosis of a status-3 run, reduced to a short label: (pattern in stderr, label),
# first match wins.
GUARDS = (
    (r"collision the step cannot resolve", "impact guard"),
    (r"needs cells no larger than the particles' enlarged spheres", "mesh check"),
    (r"cells per cross-section \(allowed for a two-way", "coarse-mesh check"),
    (r"'centroid' in a two-way coupled run needs cells", "centroid cell-size check"),
    (r"explicit drag", "explicit drag"),
    (r"virtual mass", "virtual mass"),
    (r"centroid void fraction fell below its floor", "void fraction floor"),
    (r"overlap beyond overlap_guard_fraction", "overlap guard"),
    (r"left the tube", "left the tube"),
    (r"non-finite|\bnan\b|\binf\b", "non-finite"),
    (r"KSP|diverged", "KSP diverged"),
    (r"Hertz contact time|time step check|step check", "time step check"),
    (r"void fraction", "void fraction"),
)

# Input errors that are a method's start-up refusal of a scene (status 2), not a bad case.
STARTUP_CHECKS = (r"needs cells no larger than the particles' enlarged spheres"
                  r"|cells per cross-section \(allowed for a two-way"
                  r"|'centroid' in a two-way coupled run needs cells")


# ------------------------------------------------------------------------------- points

class Point:
    """One run of a series: the base case, the keys it changes, and for the ci subset the
    outcome it must have (and the largest error a stable outcome may have)."""

    def __init__(self, series, method, parameter, value, base, keys, meta=None, ci=False,
                 expect=None, max_error=None):
        self.series = series
        self.method = method
        self.parameter = parameter
        self.value = value
        self.base = base
        self.keys = keys
        self.meta = meta or {}
        self.ci = ci
        self.expect = expect
        self.max_error = max_error

    @property
    def key(self):
        return (self.series, self.method, fmt_value(self.value))

    @property
    def ident(self):
        text = f"{self.series}-{self.method}-{self.parameter}-{fmt_value(self.value)}"
        return re.sub(r"[^A-Za-z0-9.+-]+", "_", text).strip("_")


def fmt_value(value):
    return f"{value:.6g}"


def steps_to(end, dt):
    """The step nearest dt that divides `end` into a whole number of steps."""
    return end / max(1, round(end / dt))


# Series 1: DEM step against the Hertz contact time.
DEM_FRACTIONS = (0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0)
DEM_MODULI = {"E = 300 GPa": 300.0e9, "E/1000 = 0.3 GPa": 300.0e6}
DROP_CENTRE = 0.05397  # m, the bead's centre at rest in drop.yaml (1.00 m/s at impact)


def hertz_wall_time(density, diameter, modulus, poisson, speed):
    """Hertz contact time of a sphere on a wall of its own material, as the step check
    computes it: T_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5), m* = m, R* = R, E* = E / (2 (1 - nu^2))."""
    radius = diameter / 2
    mass = density * math.pi * diameter ** 3 / 6
    e_star = modulus / (2 * (1 - poisson ** 2))
    return 2.87 * (mass ** 2 / (radius * e_star ** 2 * speed)) ** 0.2


def dem_points():
    ci = {("E/1000 = 0.3 GPa", 0.02): ("stable", 0.01),    # the documented 1 % at 2 %
          ("E/1000 = 0.3 GPa", 1.0): ("detected", None),
          ("E = 300 GPa", 0.05): ("stable", 0.02),      # STABILITY.md's 2 % to 0.05 T_H
          ("E = 300 GPa", 0.5): ("detected", None)}      # the impact guard (energy gain)
    for method, modulus in DEM_MODULI.items():
        t_h = hertz_wall_time(3690, 0.006, modulus, 0.21, 1.0)
        for fraction in DEM_FRACTIONS:
            expect = ci.get((method, fraction))
            yield Point("dem_step", method, "dt/T_H", fraction, "drop.yaml",
                        {"time": {"dem_dt": fraction * t_h},
                         "species": [{"youngs_modulus": modulus}]},
                        meta={"t_h": t_h}, ci=expect is not None,
                        expect=expect and expect[0], max_error=expect and expect[1])


# Series 2: fluid step against the Courant number.
COURANT = (0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10)
SCHEMES = ("limited_linear", "linear", "upwind")
CHANNEL = {"end": 1.37, "dz": 0.15 / 40, "u": 0.137}


def fluid_points():
    # Co = 0.05 is the series' reference (its error is 0 by definition, so only its outcome is
    # checked; the solver's accuracy on this flow is test_fluid_entrance's, within 0.3 % of
    # pisoFoam). Co = 5 against it: 4.4 % and 5.0 % measured on two builds; 10 % leaves room.
    ci = {("limited_linear", 0.05): ("stable", None),
          ("limited_linear", 5): ("stable", 0.1)}
    for scheme in SCHEMES:
        for courant in COURANT:
            dt = steps_to(CHANNEL["end"], courant * CHANNEL["dz"] / CHANNEL["u"])
            expect = ci.get((scheme, courant))
            yield Point("fluid_courant", scheme, "Courant U dt/dz", courant, "channel.yaml",
                        {"fluid": {"convection": scheme}, "time": {"fluid_dt": dt}},
                        meta={"dt": dt}, ci=expect is not None,
                        expect=expect and expect[0], max_error=expect and expect[1])


# Series 3: void fraction models against the cell size.
CELL_RATIOS = (0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0)
VOID_MODELS = ("centroid", "big_particle", "diffusion")
BED = {"diameter": 0.0048, "tube": 0.0254, "length": 0.06, "core_fraction": 0.4}


LOST_VOLUME_LIMIT = 0.05  # big_particle: share of the solid volume the clip may drop


def bed_mesh(ratio):
    """A mesh spec whose cells are about ratio bead diameters along every edge: axial layers
    of that height, the core square and the wall ring divided into cells of that width."""
    h = ratio * BED["diameter"]
    radius = BED["tube"] / 2
    core = max(1, round(2 * BED["core_fraction"] * radius / h))
    ring = max(1, round((1 - BED["core_fraction"]) * 0.85 * radius / h))
    layers = max(1, round(BED["length"] / h))
    return {"core_cells": core, "radial_cells": ring, "axial_layers": layers}


def void_points():
    # The bed is short and unsteady: its error moves with any round-off (diffusion 6 % and
    # 1.9 %, big_particle 4 % and 9.4 % measured on two builds), so 20 % and not less.
    ci = {("centroid", 0.5): ("detected", None),      # the centroid cell-size check
          ("centroid", 1.0): ("detected", None),      # the same, where it ran silently
          ("diffusion", 1.0): ("stable", 0.2),
          ("big_particle", 0.7): ("stable", 0.2),     # with clipping
          ("big_particle", 2.0): ("detected", None),  # the start-up mesh check
          ("centroid", 2.0): ("detected", None)}      # 5 cells a section: the coarse-mesh check
    for model in VOID_MODELS:
        for ratio in CELL_RATIOS:
            expect = ci.get((model, ratio))
            yield Point("void_fraction", model, "cell/d", ratio, "bed.yaml",
                        {"mesh": {"spec": bed_mesh(ratio)},
                         "coupling": {"void_fraction": model}},
                        ci=expect is not None, expect=expect and expect[0],
                        max_error=expect and expect[1])


# Series 4: drag and virtual-mass treatments against the particle response time.
DENSITY_RATIOS = (1.1, 2.0, 4.0, 8.0)
STEP_RATIOS = (0.1, 0.5, 1.0, 1.5, 1.9, 2.5, 5.0)
SETTLE = {"diameter": 0.0002, "rho_f": 1000.0, "mu": 1.0e-3}
TREATMENTS = {
    # name: (two_way, drag_treatment, virtual_mass, virtual_mass_treatment)
    "drag explicit, one-way": (False, "explicit", False, "auto"),
    "drag explicit": (True, "explicit", False, "auto"),
    "drag semi-implicit": (True, "semi_implicit", False, "auto"),
    "vm implicit": (True, "semi_implicit", True, "implicit"),
    "vm explicit": (True, "semi_implicit", True, "explicit"),
}


def wen_yu_terminal(diameter, rho_p, rho_f, mu, g=G):
    """Terminal velocity (m/s) of the Gidaspow law at eps = 1 (Wen-Yu, uncapped Schiller-
    Naumann C_d, as src/coupling/drag.hpp) and its response time m/beta (s) there."""
    volume = math.pi * diameter ** 3 / 6
    weight = (rho_p - rho_f) * volume * g

    def beta(v):
        re = rho_f * diameter * v / mu
        return volume * 18 * mu / diameter ** 2 * (1 + 0.15 * re ** 0.687)

    lo, hi = 0.0, 1.0
    while beta(hi) * hi < weight:
        hi *= 2
    while hi - lo > 1e-13 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if beta(mid) * mid < weight else (lo, mid)
    v = 0.5 * (lo + hi)
    return v, rho_p * volume / beta(v)


def coupling_points():
    # The stable points within 1 % of the terminal velocity, the bound of the one-way settling
    # test (tests/unit/coupling_run/test_settling.cpp); measured 0.00, 0.16 and 0.09 %.
    ci = {("drag explicit", 2.0, 0.5): ("stable", 0.01),
          ("drag explicit", 2.0, 2.5): ("detected", None),
          ("drag semi-implicit", 2.0, 2.5): ("stable", 0.01),
          ("vm explicit", 1.1, 1.0): ("stable", 0.01),
          ("drag explicit", 1.1, 1.9): ("detected", None)}  # slowly decaying oscillation
    for name, (two_way, drag, vm, vm_treatment) in TREATMENTS.items():
        for density_ratio in DENSITY_RATIOS:
            rho_p = density_ratio * SETTLE["rho_f"]
            v_t, tau = wen_yu_terminal(SETTLE["diameter"], rho_p, SETTLE["rho_f"], SETTLE["mu"])
            for step_ratio in STEP_RATIOS:
                dt = step_ratio * tau
                # Long enough for 15 response times and 8 fluid steps, short enough that
                # the bead stays 50 mm clear of the bottom.
                end = min(max(15 * tau, 8 * dt, 0.05), 0.04 / max(v_t, 1e-9))
                end = max(1, round(end / dt)) * dt
                method = f"{name}, rho_p/rho_f={density_ratio:g}"
                expect = ci.get((name, density_ratio, step_ratio))
                yield Point("coupling", method, "dt_f/tau_p", step_ratio, "settle.yaml",
                            {"species": [{"density": rho_p}],
                             "time": {"fluid_dt": dt, "dem_dt": dt / 10, "end": end},
                             "coupling": {"two_way": two_way, "drag_treatment": drag,
                                          "virtual_mass": vm,
                                          "virtual_mass_treatment": vm_treatment},
                             "output": {"particles_interval": end / 20,
                                        "fields_interval": end / 2,
                                        "monitor_interval": end / 20}},
                            meta={"v_t": v_t, "tau": tau, "dt": dt,
                                  "density_ratio": density_ratio},
                            ci=expect is not None, expect=expect and expect[0],
                            max_error=expect and expect[1])


GENERATORS = {"dem_step": dem_points, "fluid_courant": fluid_points,
              "void_fraction": void_points, "coupling": coupling_points}


def points(subset, series):
    out = []
    for name in series:
        for point in GENERATORS[name]():
            if subset == "full" or point.ci:
                out.append(point)
    return out


# ------------------------------------------------------------------------- case files

def yaml_scalar(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        text = repr(value)
        mantissa, _, exponent = text.partition("e")
        if exponent and "." not in mantissa:
            mantissa += ".0"  # YAML 1.1 readers need the point to see a number
        return mantissa + ("e" + (exponent if exponent[0] in "+-" else "+" + exponent)
                           if exponent else "")
    return '"' + str(value) + '"'


def yaml_flow(value):
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {yaml_flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(yaml_flow(v) for v in value) + "]"
    return yaml_scalar(value)


def yaml_block(mapping, indent=0):
    lines = []
    for key, value in mapping.items():
        if isinstance(value, dict) and not all(not isinstance(v, (dict, list))
                                               for v in value.values()):
            lines.append(" " * indent + f"{key}:")
            lines.extend(yaml_block(value, indent + 2))
        else:
            lines.append(" " * indent + f"{key}: {yaml_flow(value)}")
    return lines


def write_case(point, out_dir):
    path = os.path.join(out_dir, "cases", point.ident + ".yaml")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    text = [f"# Stability suite, series {point.series}: {point.method}, "
            f"{point.parameter} = {fmt_value(point.value)} (written by tests/stability/"
            "stability.py).",
            f"base: {os.path.join(CASES, point.base)}",
            f"name: {point.ident}"]
    text.extend(yaml_block(point.keys))
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("\n".join(text) + "\n")
    return path


# --------------------------------------------------------------------------- analysis

class Verdict(Exception):
    """Raised by a check that finds the output impossible: the point is silent."""


def read_csv_columns(path):
    if not os.path.exists(path):
        raise Verdict(f"no {os.path.basename(path)}")
    data = np.genfromtxt(path, delimiter=",", names=True, ndmin=1)
    if data.size == 0:
        raise Verdict(f"{os.path.basename(path)} is empty")
    return data


def check_particles(run_dir, case, speed_limit):
    """Finite, inside the tube (within the overlap the guard allows) and slower than
    speed_limit in every snapshot; returns the Particles."""
    p = runio.read_particles(os.path.join(run_dir, "particles.h5"), ("position", "velocity"))
    x, v = p.position, p.columns["velocity"]
    if not (np.isfinite(x).all() and np.isfinite(v).all()):
        raise Verdict("non-finite particle position or velocity (status 0)")
    spec = case["mesh"]["spec"]
    radius, length = spec["diameter"] / 2, spec["length"]
    r = p.radius[None, :]
    # The overlap guard stops a run at an overlap of this fraction of r with a wall; beyond
    # that a bead sticks out of the tube.
    slack = case["dem"]["overlap_guard_fraction"] * r
    if ((np.hypot(x[..., 0], x[..., 1]) + r > radius + slack).any()
            or (x[..., 2] - r < -slack).any() or (x[..., 2] + r > length + slack).any()):
        raise Verdict("a particle outside the tube (status 0)")
    fastest = float(np.max(np.linalg.norm(v, axis=-1)))
    if fastest > speed_limit:
        raise Verdict(f"particle speed {fastest:.3g} m/s, above {speed_limit:.3g} m/s")
    return p


def check_fields(run_dir, velocity_limit):
    """eps in (0, 1] and U finite and below velocity_limit in every field snapshot; returns
    (min eps, fields)."""
    fields = runio.read_fields(os.path.join(run_dir, "fields.h5"))
    lowest = 1.0
    for index in range(len(fields.times)):
        snap = fields.read(os.path.join(run_dir, "fields.h5"), index)
        eps, u = snap["eps"], snap["U"]
        if not (np.isfinite(eps).all() and np.isfinite(u).all() and np.isfinite(snap["p"]).all()):
            raise Verdict(f"non-finite field at t = {fields.times[index]:.4g} s (status 0)")
        if eps.min() <= 0 or eps.max() > 1 + 1e-12:  # round-off above 1 is harmless
            raise Verdict(f"eps {eps.min():.3g}..{eps.max():.3g} outside (0, 1]")
        speed = float(np.max(np.linalg.norm(u, axis=1)))
        if speed > velocity_limit:
            raise Verdict(f"fluid speed {speed:.3g} m/s, above {velocity_limit:.3g} m/s")
        lowest = min(lowest, float(eps.min()))
    return lowest, fields


def off_by_factor(value, reference):
    return not (reference / FACTOR <= value <= reference * FACTOR)


def analyse_dem(point, run_dir, case, log, _results):
    species = case["species"][0]
    target = species["restitution"]
    match = re.search(r"–bottom wall: T_H = ([0-9.eE+-]+) s, dt/T_H = ([0-9.eE+-]+)", log)
    logged = f"log T_H {match.group(1)} s, dt/T_H {match.group(2)}" if match else "no T_H in log"
    impact = math.sqrt(2 * G * (DROP_CENTRE - species["diameter"] / 2))
    # Ten times the impact speed is out of reach of a bead dropped from rest.
    p = check_particles(run_dir, case, 10 * impact)
    z = p.position[:, 0, 2] - p.radius[0]
    vz = p.columns["velocity"][:, 0, 2]
    # Free-flight speed at contact from a snapshot out of contact: v^2 + 2 g h (exact).
    speed = np.sqrt(np.maximum(vz ** 2 + 2 * G * z, 0))
    up = [i for i in range(len(z)) if vz[i] > 0 and z[i] > 0]
    if not up:
        raise Verdict(f"no rebound (restitution 0 against {target}); {logged}")
    before = [i for i in range(up[0]) if vz[i] < 0 and z[i] > 0]
    e = float(speed[up[0]] / speed[before[-1]])
    detail = f"e = {e:.4f} (target {target}); {logged}"
    if e > 1:
        raise Verdict(f"energy gained in the impact: {detail}")
    if off_by_factor(e, target):
        raise Verdict(f"restitution off by more than {FACTOR:g}x: {detail}")
    return abs(e - target) / target, detail, {"e": e}


def analyse_fluid(point, run_dir, case, log, results):
    rows = read_csv_columns(os.path.join(run_dir, "coupling.csv"))
    dp = float(rows["inlet_pressure"][-1])
    courant = float(np.max(rows["max_courant"]))
    u_in = case["fluid"]["inlet_velocity"]
    # An empty tube's laminar profile peaks at 2 U; 20 U is no flow field.
    check_fields(run_dir, 20 * u_in)
    if not math.isfinite(dp) or dp <= 0:
        raise Verdict(f"pressure drop {dp} Pa")
    detail = (f"dp = {dp:.4f} Pa at t = {rows['time'][-1]:.4g} s; dt {point.meta['dt']:.4g} s, "
              f"max Co {courant:.3g}")
    reference = finest_reference(point, results, "dp")
    if reference is None:  # the finest point of its method: the reference itself
        return 0.0, detail + " (the reference)", {"dp": dp}
    ref_value, ref_label = reference
    if off_by_factor(dp, ref_value):
        raise Verdict(f"pressure drop off by more than {FACTOR:g}x from {ref_label}: {detail}")
    return abs(dp - ref_value) / ref_value, detail + f"; against {ref_label}", {"dp": dp}


def finest_reference(point, results, metric):
    """(value, label) of `metric` at the smallest parameter value below the point's of its
    method that has been run and is stable, or None (the point is the finest)."""
    best = None
    for other in results.values():
        if (other["series"], other["method"]) != (point.series, point.method):
            continue
        if other["outcome"] != "stable" or metric not in other.get("metrics", {}):
            continue
        if float(other["value"]) >= point.value:
            continue
        if best is None or float(other["value"]) < float(best["value"]):
            best = other
    if best is None:
        return None
    return best["metrics"][metric], f"{best['parameter']} = {best['value']}"


def analyse_void(point, run_dir, case, log, _results):
    species = case["species"][0]
    rho_f = case["fluid"]["density"]
    spec = case["mesh"]["spec"]
    area = math.pi * spec["diameter"] ** 2 / 4
    volume = species["count"] * math.pi * species["diameter"] ** 3 / 6
    weight = volume * (species["density"] - rho_f) * G / area
    # The beads fall at most some 0.5 m/s here; 5 m/s is no bed.
    check_particles(run_dir, case, 5.0)
    eps_min, fields = check_fields(run_dir, 50 * case["fluid"]["inlet_velocity"])
    rows = read_csv_columns(os.path.join(run_dir, "coupling.csv"))
    raw = float(np.min(rows["min_eps"]))
    monitor = read_csv_columns(os.path.join(run_dir, "monitor.csv"))
    end = case["time"]["end"]
    late = monitor["time"] >= 2 * end / 3 - 1e-9  # the last third: the bed has collapsed
    dp = float(np.mean(monitor["pressure_drop"][late]))
    cells = fields.cells
    cell_volumes = geometry.hexahedron_volumes(fields.points, cells)
    detail = (f"dp = {dp:.2f} Pa vs buoyant weight {weight:.2f} Pa; cell volume "
              f"{np.cbrt(cell_volumes.mean()) / species['diameter']:.2f}^3 d^3, "
              f"{len(cells)} cells; min eps {eps_min:.3f} (fields), {raw:.3f} (raw)")
    clip = re.search(r"void fraction at t = 0: .*?clipped ([0-9.eE+-]+) m3", log)
    if case["coupling"]["void_fraction"] == "big_particle":
        alpha_min = case["coupling"]["big_particle_alpha_min"]
        lost = 0.0
        for index in range(len(fields.times)):
            eps = fields.read(os.path.join(run_dir, "fields.h5"), index)["eps"]
            lost = max(lost, 1 - float(np.sum((1 - eps) * cell_volumes)) / volume)
        detail += (f"; clipped at t = 0 (log) {clip.group(1) if clip else '?'} m3, volume "
                   f"missing from the fields up to {100 * max(lost, 0):.1f} % "
                   f"(eps clipped at {alpha_min:g}, not reported after t = 0)")
        # The clip is the model (CFDEM's), but beyond this share of the solid volume the
        # fluid carries a bed visibly lighter than the DEM's.
        if lost > LOST_VOLUME_LIMIT:
            raise Verdict(f"{100 * lost:.1f} % of the solid volume lost to the clip: {detail}")
    elif raw <= 0:  # centroid and diffusion never clip: a cell fuller than its volume
        raise Verdict(f"deposited eps {raw:.3f} <= 0 (coupling.csv min_eps): {detail}")
    if off_by_factor(dp, weight):
        raise Verdict(f"pressure drop off by more than {FACTOR:g}x: {detail}")
    return abs(dp - weight) / weight, detail, {"dp": dp}


def analyse_coupling(point, run_dir, case, log, _results):
    v_t, tau = point.meta["v_t"], point.meta["tau"]
    # Five times the terminal velocity is out of reach of a bead starting at rest.
    p = check_particles(run_dir, case, 5 * v_t)
    check_fields(run_dir, 5 * v_t)
    vz = p.columns["velocity"][:, 0, 2]
    z = p.position[:, 0, 2]
    v_end = -float(vz[-1])
    detail = (f"v = {v_end:.5g} m/s vs terminal {v_t:.5g} m/s; tau_p {tau:.4g} s, "
              f"dt_f {point.meta['dt']:.4g} s, fall {1000 * (z[0] - z[-1]):.1f} mm")
    if (vz > 0.1 * v_t).any():  # a settling bead in still water never moves up
        raise Verdict(f"the bead moved up at {vz.max():.3g} m/s: {detail}")
    if off_by_factor(v_end, v_t):
        raise Verdict(f"settling speed off by more than {FACTOR:g}x: {detail}")
    return abs(v_end - v_t) / v_t, detail, {"v": v_end}


ANALYSES = {"dem_step": analyse_dem, "fluid_courant": analyse_fluid,
            "void_fraction": analyse_void, "coupling": analyse_coupling}


def guard_label(stderr):
    message = next((line for line in stderr.splitlines() if line.startswith("error:")), "")
    for pattern, label in GUARDS:
        if re.search(pattern, message, re.IGNORECASE):
            return label, message
    return (message[7:47] or "no message"), message


def run_point(point, out_dir, tubebed):
    case_path = write_case(point, out_dir)
    run_dir = os.path.join(out_dir, "runs", point.ident)
    if os.path.exists(run_dir):
        shutil.rmtree(run_dir)  # left by an interrupted map
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    start = time.monotonic()
    try:
        result = subprocess.run([tubebed, "run", case_path, "-o", run_dir], env=env,
                                capture_output=True, text=True, timeout=RUN_TIMEOUT)
        status, stdout, stderr = result.returncode, result.stdout, result.stderr
    except subprocess.TimeoutExpired as expired:
        status, stdout, stderr = None, expired.stdout or "", expired.stderr or ""
        stdout = stdout if isinstance(stdout, str) else stdout.decode(errors="replace")
        stderr = stderr if isinstance(stderr, str) else stderr.decode(errors="replace")
    wall = time.monotonic() - start
    os.makedirs(run_dir, exist_ok=True)
    with open(os.path.join(run_dir, "stderr.txt"), "w", encoding="utf-8") as handle:
        handle.write(stderr)
    row = {"series": point.series, "method": point.method, "parameter": point.parameter,
           "value": fmt_value(point.value), "outcome": "", "guard": "", "error": "",
           "wall_seconds": f"{wall:.1f}", "detail": "", "metrics": {}}
    if status == 3:
        row["outcome"] = "detected"
        row["guard"], message = guard_label(stderr)
        row["detail"] = message[7:160]
    elif status == 0:
        try:
            case = caseyaml.load(os.path.join(run_dir, "case.yaml"))
            with open(os.path.join(run_dir, "log.txt"), encoding="utf-8") as handle:
                log = handle.read()
            error, detail, metrics = ANALYSES[point.series](point, run_dir, case, log,
                                                            RESULTS)
            row["outcome"] = "stable"
            row["error"] = "" if error is None else f"{error:.4g}"
            row["detail"], row["metrics"] = detail, metrics
        except (Verdict, runio.RunError) as verdict:
            row["outcome"] = "silent"
            row["detail"] = str(verdict)
    elif status == 2 and re.search(STARTUP_CHECKS, stderr):
        # A start-up check that refuses the method on this scene: detected before any step.
        row["outcome"] = "detected"
        row["guard"], message = guard_label(stderr)
        row["detail"] = message[7:160]
    elif status == 2:
        raise SystemExit(f"{case_path}: input error (status 2), a bug of the suite:\n{stderr}")
    else:
        row["outcome"] = "silent"
        row["detail"] = (f"no result within {RUN_TIMEOUT} s" if status is None else
                         f"exit status {status} without a diagnosis")
    with open(os.path.join(run_dir, "stability.json"), "w", encoding="utf-8") as handle:
        json.dump(row, handle, indent=1)
    return row


# ------------------------------------------------------------------------------ driver

RESULTS = {}  # key -> row of every point done, for the references of later points


def load_results(out_dir):
    path = os.path.join(out_dir, "results.csv")
    if not os.path.exists(path):
        return
    with open(path, encoding="utf-8") as handle:
        for row in csv.DictReader(handle):
            key = (row["series"], row["method"], row["value"])
            row["metrics"] = {}
            summary = os.path.join(out_dir, "runs", Point(row["series"], row["method"],
                                   row["parameter"], float(row["value"]), "", {}).ident,
                                   "stability.json")
            if os.path.exists(summary):
                with open(summary, encoding="utf-8") as saved:
                    row["metrics"] = json.load(saved).get("metrics", {})
            RESULTS[key] = row


def append_result(out_dir, row):
    path = os.path.join(out_dir, "results.csv")
    new = not os.path.exists(path)
    with open(path, "a", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        if new:
            writer.writerow(COLUMNS)
        writer.writerow([row[c] for c in COLUMNS])


def default_tubebed():
    return os.environ.get("TUBEBED_BIN") or os.path.join(ROOT, "build", "bin", "tubebed")


def has_keys(tubebed, keys):
    schema = subprocess.run([tubebed, "check", "--schema"], capture_output=True, text=True)
    return all(k in schema.stdout for k in keys)


def command_run(args):
    tubebed = os.path.abspath(args.tubebed or default_tubebed())
    if not os.access(tubebed, os.X_OK):
        raise SystemExit(f"stability: no tubebed at {tubebed} (--tubebed or TUBEBED_BIN)")
    if args.fresh:
        for name in ("results.csv", "cases", "runs"):
            path = os.path.join(args.out_dir, name)
            if os.path.isdir(path):
                shutil.rmtree(path)
            elif os.path.exists(path):
                os.remove(path)
    os.makedirs(args.out_dir, exist_ok=True)
    load_results(args.out_dir)
    series = args.series or list(SERIES)
    if "coupling" in series and not has_keys(tubebed,
                                             ("drag_treatment", "virtual_mass_treatment")):
        raise SystemExit("stability: this tubebed has no coupling.drag_treatment and "
                         "coupling.virtual_mass_treatment; the coupling series needs them")
    failures = []
    todo = points(args.subset, series)
    # The finest point of a method runs first: it is the reference of the others.
    todo.sort(key=lambda p: (SERIES.index(p.series), p.method, p.value))
    for number, point in enumerate(todo, 1):
        row = RESULTS.get(point.key)
        if row is None:
            row = run_point(point, args.out_dir, tubebed)
            RESULTS[point.key] = row
            append_result(args.out_dir, row)
            state = "ran"
        else:
            state = "done before"
        print(f"[{number}/{len(todo)}] {point.series} | {point.method} | {point.parameter} = "
              f"{fmt_value(point.value)}: {row['outcome']}"
              f"{' (' + row['guard'] + ')' if row['guard'] else ''}"
              f"{' error ' + row['error'] if row['error'] else ''} [{state}, "
              f"{row['wall_seconds']} s] {row['detail']}", flush=True)
        if row["outcome"] == "silent":
            failures.append(f"SILENT {point.series} | {point.method} | {point.parameter} = "
                            f"{fmt_value(point.value)}: {row['detail']}")
        if args.subset == "ci" and point.expect:
            if row["outcome"] != point.expect:
                failures.append(f"EXPECTED {point.expect}, got {row['outcome']}: "
                                f"{point.series} | {point.method} | {fmt_value(point.value)}")
            elif (point.max_error is not None and row["error"] != ""
                  and float(row["error"]) > point.max_error):
                failures.append(f"ERROR {row['error']} above {point.max_error}: "
                                f"{point.series} | {point.method} | {fmt_value(point.value)}")
    for line in failures:
        print(line, file=sys.stderr)
    print(f"stability: {len(todo)} points, {len(failures)} failure(s); "
          f"{os.path.join(args.out_dir, 'results.csv')}")
    return 1 if failures else 0


def command_list(args):
    for point in points(args.subset, args.series or list(SERIES)):
        expect = f"  expect {point.expect}" if point.expect else ""
        print(f"{point.series} | {point.method} | {point.parameter} = "
              f"{fmt_value(point.value)}{expect}")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    for name in ("run", "list"):
        sub = commands.add_parser(name)
        if name == "run":
            sub.add_argument("out_dir", metavar="OUT_DIR", help="cases, runs and results.csv")
            sub.add_argument("--tubebed", help="the tubebed binary")
            sub.add_argument("--fresh", action="store_true",
                             help="forget OUT_DIR's earlier results, cases and runs first")
        sub.add_argument("--subset", choices=("ci", "full"), default="full")
        sub.add_argument("--series", nargs="+", choices=SERIES, help="default: every series")
    args = parser.parse_args(argv)
    return command_run(args) if args.command == "run" else command_list(args)


if __name__ == "__main__":
    sys.exit(main())
