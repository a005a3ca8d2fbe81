"""Synthetic run folders with known answers, written in the layout of docs/output.md (what
src/io writes): a case file, particles.h5 (rows shuffled, plus an incomplete snapshot as a
killed run leaves it), and optionally fields.h5 and monitor.csv."""

import math
import os

import h5py
import numpy as np

D = 0.0254
R = D / 2


def case_yaml(counts=(150, 150), velocity=0.137, diameters=(0.006, 0.0048),
              densities=(3690, 2760), diameter=D, name="synthetic", extra=""):
    """A resolved case; `extra` (YAML text) is appended, e.g. a dem section."""
    species = ""
    for k, (count, d, rho) in enumerate(zip(counts, diameters, densities), start=1):
        species += (f'  - name: "s{k}"\n    diameter: {d}  # m\n    density: {rho}  # kg/m³\n'
                    f"    youngs_modulus: 1.0e+9  # Pa\n    poisson_ratio: 0.3\n"
                    f"    restitution: 0.5\n    friction: 0.5\n    count: {count}\n")
    return ("# Resolved case: every key with its value, defaults filled in (SI units).\n"
            f'name: "{name}"\nmesh:\n  spec:\n'
            f"    diameter: {diameter}  # m\n    length: 0.45  # m\n"
            "    core_cells: 8\n    radial_cells: 8\n    axial_layers: 100\n"
            f"fluid:\n  density: 1000  # kg/m³\n  viscosity: 0.001  # Pa·s\n"
            f"  inlet_velocity: {velocity}  # m/s\n"
            "gravity: [0, 0, -9.81]  # m/s²\nspecies:\n" + species +
            "time:\n  end: 20  # s\n  fluid_dt: 0.0005  # s\n  dem_dt: 1.0e-06  # s\n"
            'output:\n  directory: ""\n  particles_interval: 0.05  # s\n' + extra)


def deposit(radii, rng, diameter=D, z0=0.0):
    """Ballistic deposition in the tube: each sphere, in the given order, drops at a random
    lateral position to the lowest height where it touches the floor or another sphere."""
    radius_tube = diameter / 2
    placed = np.zeros((0, 3))
    placed_r = np.zeros(0)
    for r in radii:
        best = None
        for _ in range(12):  # keep the lowest of a few random drops: a denser bed
            rho = (radius_tube - r) * math.sqrt(rng.random())
            angle = 2 * math.pi * rng.random()
            x, y = rho * math.cos(angle), rho * math.sin(angle)
            z = z0 + r
            if len(placed):
                gap2 = (placed[:, 0] - x) ** 2 + (placed[:, 1] - y) ** 2
                reach = (placed_r + r) ** 2
                touching = gap2 < reach
                if touching.any():
                    z = max(z, float((placed[touching, 2] + np.sqrt(reach[touching] -
                                                                    gap2[touching])).max()))
            if best is None or z < best[2]:
                best = (x, y, z)
        placed = np.vstack([placed, best])
        placed_r = np.append(placed_r, r)
    return placed


def write_particles(path, times, ids, species, radius, positions, case_text, rng=None,
                    velocity=None, add_incomplete=True, contacts_every=0):
    """positions: (T, N, 3). Rows of each snapshot in a random order, as from several ranks."""
    rng = rng or np.random.default_rng(0)
    with h5py.File(path, "w") as f:
        f.attrs["format"] = np.bytes_("tubebed-particles")
        f.attrs["format_version"] = np.int64(1)
        f.attrs["case_yaml"] = np.bytes_(case_text.encode("utf-8"))
        for step, t in enumerate(times):
            g = f.create_group(f"step_{step:08d}")
            order = rng.permutation(len(ids))
            g["id"] = ids[order].astype(np.int64)
            g["species"] = species[order].astype(np.int32)
            g["radius"] = radius[order].astype(np.float64)
            g["position"] = positions[step][order]
            v = velocity[step][order] if velocity is not None else np.zeros((len(ids), 3))
            g["velocity"] = v
            for name in ("omega", "force_fluid", "force_contact"):
                g[name] = np.zeros((len(ids), 3))
            if contacts_every and step % contacts_every == 0:
                g["contacts"] = contact_list(ids, radius, positions[step])
            g.attrs["step"] = np.int64(step)
            g.attrs["time"] = np.float64(t)
        if add_incomplete:  # the snapshot in flight when a run was killed: no `time`
            g = f.create_group(f"step_{len(times):08d}")
            g["id"] = ids.astype(np.int64)


CONTACT_TYPE = np.dtype([("id_a", "<i8"), ("id_b", "<i8"), ("force", "<f8")])


def contact_list(ids, radius, position, reach=0.0005, diameter=D):
    """Pairs closer than the sum of their radii + reach, force = 1e-3·(id_a + id_b) N; and
    tube-wall contacts (id −1, force 0.5e-3·id) of particles within reach of the wall."""
    rows = []
    gap = np.linalg.norm(position[:, None, :] - position[None, :, :], axis=2)
    near = gap < radius[:, None] + radius[None, :] + reach
    for a, b in zip(*np.nonzero(np.triu(near, k=1))):
        rows.append((ids[a], ids[b], 1e-3 * (ids[a] + ids[b])))
    radial = np.hypot(position[:, 0], position[:, 1])
    for a in np.flatnonzero(radial + radius > diameter / 2 - reach):
        rows.append((ids[a], -1, 0.5e-3 * ids[a]))
    return np.array(rows, dtype=CONTACT_TYPE)


def inversion_run(run_dir, ramp=10.0, end=20.0, dt=0.05, rest=0.5, sway=0.002, seed=1,
                  counts=(150, 150), velocity=0.137, contacts_every=0, case_text=None,
                  pinned=0):
    """Case I-like bed: species 2 deposited below species 1; from t = 0 to `ramp` every
    particle moves on a straight line to its place in the inverted, expanded bed (species 1
    below); after that the whole bed sways up and down by `sway` (m) with a 2 s period, but for
    `pinned` species-2 particles, which sit against the tube's top (0.45 m) from t = 0.
    case_text replaces the case_yaml() written. Returns what the answers are computed from."""
    rng = np.random.default_rng(seed)
    n1, n2 = counts
    r1, r2 = 0.003, 0.0024
    species = np.array([2] * n2 + [1] * n1, dtype=np.int32)
    radius = np.where(species == 1, r1, r2)
    start = deposit(radius, rng)
    inverted_order = np.concatenate([np.flatnonzero(species == 1), np.flatnonzero(species == 2)])
    final = np.empty_like(start)
    final[inverted_order] = deposit(radius[inverted_order], rng)
    final[:, 2] *= 1.3  # expanded by the flow
    times = np.round(np.arange(-rest, end + dt / 2, dt), 10)
    frac = np.clip(times / ramp, 0.0, 1.0)[:, None, None]
    positions = start[None] + frac * (final - start)[None]
    shift = np.where(times > ramp, sway * np.sin(2 * math.pi * (times - ramp) / 2.0), 0.0)
    positions[:, :, 2] += shift[:, None]
    for k, i in enumerate(np.flatnonzero(species == 2)[:pinned]):
        angle = 2 * math.pi * k / max(pinned, 1)
        at = times >= 0
        positions[at, i, :] = (0.006 * math.cos(angle), 0.006 * math.sin(angle), 0.45 - radius[i])
    ids = np.arange(len(species), dtype=np.int64) * 3 + 5  # ids need not be 0..N-1
    os.makedirs(run_dir, exist_ok=True)
    text = case_text or case_yaml(counts=counts, velocity=velocity)
    with open(os.path.join(run_dir, "case.yaml"), "w", encoding="utf-8") as handle:
        handle.write(text)
    write_particles(os.path.join(run_dir, "particles.h5"), times, ids, species, radius, positions,
                    text, rng, contacts_every=contacts_every)
    return {"times": times, "ids": ids, "species": species, "radius": radius, "start": start,
            "final": final, "positions": positions, "shift": shift, "ramp": ramp}


def box_fields(run_dir, times, nx=4, ny=4, nz=30, length=0.12, diameter=D):
    """fields.h5 on a box mesh of nx × ny × nz hexahedra spanning the tube's square
    [-R, R]² × [0, length]: ε = 0.4 + z (per layer), U = (0, 0, 0.137/ε), p = 1000·(length − z)
    + 100 t; returns the layer centre heights."""
    radius_tube = diameter / 2
    xs = np.linspace(-radius_tube, radius_tube, nx + 1)
    ys = np.linspace(-radius_tube, radius_tube, ny + 1)
    zs = np.linspace(0.0, length, nz + 1)
    points = np.array([(x, y, z) for z in zs for y in ys for x in xs])

    def point(i, j, k):
        return (k * (ny + 1) + j) * (nx + 1) + i

    cells = []
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                cells.append([point(i, j, k), point(i + 1, j, k), point(i + 1, j + 1, k),
                              point(i, j + 1, k), point(i, j, k + 1), point(i + 1, j, k + 1),
                              point(i + 1, j + 1, k + 1), point(i, j + 1, k + 1)])
    cells = np.array(cells, dtype=np.int64)
    zc = points[cells][:, :, 2].mean(axis=1)
    with h5py.File(os.path.join(run_dir, "fields.h5"), "w") as f:
        f.attrs["format"] = np.bytes_("tubebed-fields")
        f["mesh/points"] = points
        f["mesh/cells"] = cells
        for step, t in enumerate(times):
            g = f.create_group(f"step_{step:08d}")
            eps = 0.4 + zc
            g["eps"] = eps
            g["U"] = np.stack([np.zeros_like(zc), np.zeros_like(zc), 0.137 / eps], axis=1)
            g["p"] = 1000.0 * (length - zc) + 100.0 * t
            g.attrs["time"] = np.float64(t)
    return 0.5 * (zs[1:] + zs[:-1])


def monitor_csv(run_dir, times, pressure_drop, z_top=None, z_int=None, wall_time=None,
                cpu_time=None):
    """wall_time: per row (default 0.1 s a row); cpu_time: per row, or None for a file written
    before the column existed."""
    with open(os.path.join(run_dir, "monitor.csv"), "w", encoding="utf-8") as handle:
        handle.write("time,wall_time,ksp_iterations,mass_imbalance,pressure_drop,"
                     "kinetic_energy,max_overlap,z_top,z_int" +
                     (",cpu_time" if cpu_time is not None else "") + "\n")
        for k, t in enumerate(times):
            top = "nan" if z_top is None else repr(float(z_top[k]))
            interface = "nan" if z_int is None else repr(float(z_int[k]))
            wall = 0.1 * k if wall_time is None else float(wall_time[k])
            cpu = "" if cpu_time is None else f",{float(cpu_time[k])!r}"
            handle.write(f"{t!r},{wall!r},12,1e-14,{float(pressure_drop[k])!r},1e-6,1e-6,"
                         f"{top},{interface}{cpu}\n")
        handle.write("20.5,99,1")  # a row cut short by a killed run


def log_txt(run_dir, ranks, name="synthetic"):
    """log.txt as tubebed starts it; one run segment per entry of `ranks` (a restart appends)."""
    with open(os.path.join(run_dir, "log.txt"), "w", encoding="utf-8") as handle:
        for n in ranks:
            handle.write(f"tubebed 0.1.0: case '{name}' on {n} {'rank' if n == 1 else 'ranks'}, "
                         f"run folder {run_dir}\nmesh: 32000 cells\n")
