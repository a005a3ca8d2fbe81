"""equilibrium: the bed heights that the drag laws themselves predict for a fully fluidized,
segregated bed, as a yardstick for the simulated heights after the inversion.

For each species alone, the homogeneous 1-D steady state: particles at rest in a uniform bed
of fluid fraction ε, interstitial velocity Ū/ε. The fluid's momentum balance makes the
dynamic pressure gradient carry the drag of the particles (ε (−dp/dz) = n β Ū/ε), so each
particle feels its drag plus −V_p dp/dz, together β Ū/ε², and ε is the value at which that
equals its buoyant weight (ρ_p − ρ_f) g V_p. β is the code's own law (src/coupling/drag.hpp):
Gidaspow as CFDEM codes it and Di Felice. With species 1 at the bottom (after the inversion),
z_int = N₁V₁/(A(1 − ε₁)) and z_top = z_int + N₂V₂/(A(1 − ε₂)). Wall friction, the wall's shear
on the fluid and mixing at the interface are left out: a simulation of the same law that
fluidizes freely should come close to these heights; one far above them holds plugs or gaps.

A second table holds the measured heights against themselves: each species' layer after the
inversion (species 1 from the floor to z_int, species 2 from z_int to z_top) over that layer's
measured height at minimum fluidization (the paper's h_mf1, h_mf2). A fluidized layer stands
at least at h_mf, and at one Ū the same beads expand alike whatever their number, so the spread
of h/h_mf over the beds of one Ū is a floor on how closely any model can meet all of them.

With no RUN_DIR it takes the paper's eight runs (cases/paper/); with run folders, each one's
case.yaml (species, fluid, inlet velocity, tube diameter, drag law)."""

import csv
import math
import os

from . import caseyaml, scene, style
from .style import plt

GRAVITY = 9.81


def gidaspow(eps, d, slip, rho, mu):
    """β/V_p (kg/(m³ s)), as GidaspowDrag in src/coupling/drag.hpp (no Newton cap)."""
    if eps <= 0.8:
        return 150 * (1 - eps) * mu / (eps * d * d) + 1.75 * rho * slip / d
    nu = mu / rho
    re = d * eps * slip / nu
    cd_slip = 24 * nu / (d * eps) * (1 + 0.15 * re ** 0.687)
    return 0.75 * rho * eps * cd_slip / (d * eps ** 2.65)


def di_felice(eps, d, slip, rho, mu):
    """β/V_p, as DiFeliceDrag in src/coupling/drag.hpp."""
    nu = mu / rho
    re = d * eps * slip / nu
    chi = 3.7 - 0.65 * math.exp(-0.5 * (1.5 - math.log10(re)) ** 2) if re > 0 else 3.7
    cd_slip = (0.63 * math.sqrt(slip) + 4.8 * math.sqrt(nu / (d * eps))) ** 2
    volume = math.pi * d ** 3 / 6
    return 0.125 * cd_slip * rho * math.pi * d * d * eps ** (2 - chi) / volume


LAWS = {"gidaspow": gidaspow, "di_felice": di_felice}


def equilibrium_eps(law, d, rho_p, velocity, rho, mu):
    """ε at which the drag and the dynamic pressure gradient carry the buoyant weight; 1 when
    even a lone particle falls (Ū below its terminal velocity is not reached); nan if the bed
    cannot fluidize below ε = 0.3."""
    def excess(eps):
        slip = velocity / eps
        return law(eps, d, slip, rho, mu) * slip / eps - (rho_p - rho) * GRAVITY
    lo, hi = 0.3, 1.0
    if excess(hi) >= 0:
        return 1.0
    if excess(lo) < 0:
        return math.nan
    # The total force falls with ε on each branch; Gidaspow's jump at 0.8 may leave no root
    # there, and bisection then lands on the jump, which is the bed's balance point.
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def predict(run):
    """run: dict with D, rho, mu, U, species [(d, rho_p, count)]: ε and heights per law."""
    area = math.pi * run["D"] ** 2 / 4
    out = {}
    for name, law in LAWS.items():
        layers, eps = [], []
        for d, rho_p, count in run["species"]:
            e = equilibrium_eps(law, d, rho_p, run["U"], run["rho"], run["mu"])
            eps.append(e)
            solid = count * math.pi * d ** 3 / 6
            layers.append(solid / (area * (1 - e)) if e < 1 else math.inf)
        z_int = layers[0] / run["D"]
        out[name] = {"eps": eps, "z_int": z_int, "z_top": sum(layers) / run["D"]}
    return out


PAPER_SPECIES = [(6.0e-3, 3690.0), (4.8e-3, 2760.0)]


def paper_runs():
    runs = []
    for counts, (case, _) in scene.CASES.items():
        for velocity in (0.137, 0.164):
            runs.append({"name": f"{case}-{velocity:.3f}", "case": case, "U": velocity,
                         "D": 0.0254, "rho": 1000.0, "mu": 1.0e-3,
                         "species": [(d, rho, n) for (d, rho), n in zip(PAPER_SPECIES, counts)]})
    return runs


def run_from_dir(run_dir):
    path = os.path.join(run_dir, "case.yaml")
    c = caseyaml.load(path)
    species = [(float(s["diameter"]), float(s["density"]), int(s["count"])) for s in c["species"]]
    spec = (c.get("mesh") or {}).get("spec") or {}
    counts = [s[2] for s in species]
    return {"name": os.path.basename(os.path.normpath(run_dir)), "case": scene.case_name(counts),
            "U": float(c["fluid"]["inlet_velocity"]), "D": float(spec.get("diameter", 0.0254)),
            "rho": float(c["fluid"]["density"]), "mu": float(c["fluid"]["viscosity"]),
            "species": species}


def layer_expansions(run, z_int, z_top):
    """Each species' layer (species 1 below z_int, species 2 from z_int to z_top; heights over
    D) over its height at minimum fluidization (scene.LAYER_HMF by species and count); nan
    where the count has no measured h_mf."""
    counts = [s[2] for s in run["species"]]
    layers = [z_int * run["D"], (z_top - z_int) * run["D"]]
    return [layer / scene.LAYER_HMF[(k + 1, counts[k])] if (k + 1, counts[k]) in scene.LAYER_HMF
            else math.nan for k, layer in enumerate(layers[:len(counts)])]


def layer_table(rows):
    """Markdown: the measured and predicted layers over h_mf, and per species and Ū the spread
    of the measured ones (largest over smallest)."""
    lines = ["| run | measured h₁/h_mf1 | h₂/h_mf2 | Gidaspow h₁/h_mf1 | h₂/h_mf2 "
             "| Di Felice h₁/h_mf1 | h₂/h_mf2 |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['run']} | {r['layer1_measured']:.2f} | {r['layer2_measured']:.2f} "
                     f"| {r['layer1_gidaspow']:.2f} | {r['layer2_gidaspow']:.2f} "
                     f"| {r['layer1_di_felice']:.2f} | {r['layer2_di_felice']:.2f} |")
    notes = []
    for velocity in sorted({r["U"] for r in rows}):
        for k, name in ((1, "species 1"), (2, "species 2")):
            values = [(r[f"layer{k}_measured"], r["run"]) for r in rows
                      if r["U"] == velocity and math.isfinite(r[f"layer{k}_measured"])]
            if len(values) < 2:
                continue
            low, high = min(values), max(values)
            notes.append(f"- Ū = {velocity} m/s, {name}: measured h/h_mf from {low[0]:.2f} "
                         f"({low[1]}) to {high[0]:.2f} ({high[1]}), a spread of "
                         f"{(high[0] / low[0] - 1) * 100:.0f} %"
                         + (" (below 1: lower than the same beads stand at minimum "
                            "fluidization)" if low[0] < 1 else "")
                         + f"; one expansion for both misses each by at least "
                         f"{(high[0] - low[0]) / (high[0] + low[0]) * 100:.1f} %.")
    return "\n".join(lines) + ("\n\n" + "\n".join(notes) if notes else "")


def add_arguments(parser):
    parser.add_argument("run_dir", metavar="RUN_DIR", nargs="*",
                        help="run folders (default: the paper's eight runs)")
    parser.add_argument("--reference", default=scene.REFERENCE_TABLE,
                        help="table of measured heights to set beside the prediction")
    parser.add_argument("--out", default=None,
                        help="output folder (default FIRST_RUN/post, else runs/paper/post)")


def main(args):
    runs = [run_from_dir(d) for d in args.run_dir] if args.run_dir else paper_runs()
    reference = scene.read_reference(args.reference)
    out = args.out or (os.path.join(args.run_dir[0], "post") if args.run_dir
                       else os.path.join("runs", "paper", "post"))
    os.makedirs(out, exist_ok=True)
    rows = []
    for run in runs:
        p = predict(run)
        ref = next((r for r in reference if r["case"] == run["case"]
                    and abs(r["U"] - run["U"]) <= 0.02 * r["U"]), None)
        row = {"run": run["name"], "U": run["U"]}
        for law in LAWS:
            row[f"eps1_{law}"] = p[law]["eps"][0]
            row[f"eps2_{law}"] = p[law]["eps"][1] if len(p[law]["eps"]) > 1 else math.nan
            row[f"z_int_{law}"] = p[law]["z_int"]
            row[f"z_top_{law}"] = p[law]["z_top"]
        row["z_int_measured"] = ref["z_int"] if ref else math.nan
        row["z_top_measured"] = ref["z_top"] if ref else math.nan
        for source in ("measured", *LAWS):
            layers = layer_expansions(run, row[f"z_int_{source}"], row[f"z_top_{source}"])
            layers += [math.nan] * (2 - len(layers))
            row[f"layer1_{source}"], row[f"layer2_{source}"] = layers[:2]
        rows.append(row)
    with open(os.path.join(out, "equilibrium.csv"), "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| run | ε₁/ε₂ Gidaspow | z_int/D | z_top/D | ε₁/ε₂ Di Felice | z_int/D | z_top/D "
             "| measured z_int/D | z_top/D | Gidaspow z_top vs measured |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        diff = (r["z_top_gidaspow"] / r["z_top_measured"] - 1) * 100
        lines.append(
            f"| {r['run']} | {r['eps1_gidaspow']:.3f}/{r['eps2_gidaspow']:.3f} "
            f"| {r['z_int_gidaspow']:.2f} | {r['z_top_gidaspow']:.2f} "
            f"| {r['eps1_di_felice']:.3f}/{r['eps2_di_felice']:.3f} "
            f"| {r['z_int_di_felice']:.2f} | {r['z_top_di_felice']:.2f} "
            f"| {r['z_int_measured']:.1f} | {r['z_top_measured']:.1f} | {diff:+.0f} % |")
    table = "\n".join(lines)
    layers = layer_table(rows)
    with open(os.path.join(out, "equilibrium.md"), "w", encoding="utf-8") as handle:
        handle.write("# Fully fluidized, segregated bed heights of the drag laws (1-D)\n\n"
                     "`python3 -m postproc equilibrium` (see its --help for the model).\n\n"
                     + table + "\n\n"
                     "### Each species' layer after the inversion over its height at minimum "
                     "fluidization\n\n"
                     "A fluidized layer stands at least at h_mf, and at one Ū the same beads "
                     "expand alike whatever their number: the measured spread at one Ū bounds "
                     "how closely a model can meet every bed.\n\n" + layers + "\n")
    print(table)
    print()
    print(layers)

    fig, ax = plt.subplots(figsize=(style.DOUBLE_COLUMN, 3.2))
    x = list(range(len(rows)))
    # z_top filled, z_int open; one colour per source.
    for key, marker, colour, label in (("measured", "s", "black", "experiment"),
                                       ("gidaspow", "o", style.colour(1), "Gidaspow"),
                                       ("di_felice", "^", style.colour(2), "Di Felice")):
        ax.plot(x, [r[f"z_top_{key}"] for r in rows], marker, color=colour, linestyle="none",
                label=f"$z_{{top}}/D$, {label}")
        ax.plot(x, [r[f"z_int_{key}"] for r in rows], marker, color=colour, fillstyle="none",
                linestyle="none", label=f"$z_{{int}}/D$, {label}")
    ax.set_xticks(x)
    ax.set_xticklabels([r["run"] for r in rows], rotation=30)
    ax.set_ylabel("height after the inversion / D")
    ax.legend(fontsize=6, ncol=3, loc="upper left")
    figure = style.save(fig, out, "equilibrium")
    print(f"   figure {figure}")
