"""Reading a run folder: the resolved case, particles.h5, fields.h5 and monitor.csv (layout in
docs/output.md). Snapshots that a killed run left incomplete (a group without its `time`
attribute or without a dataset) are skipped; particle rows are sorted by id."""

import math
import os

import h5py
import numpy as np

from . import caseyaml

PARTICLE_COLUMNS = ("id", "species", "radius", "position", "velocity", "omega", "force_fluid",
                    "force_contact")
FIELD_COLUMNS = ("eps", "U", "p")
DEFAULT_DIAMETER = 0.0254  # m, the reference tube (the paper's), when nothing else says


class RunError(RuntimeError):
    pass


def _step_groups(handle, required):
    """(time, name) of the complete snapshots, in time order."""
    out = []
    for name in handle:
        if not name.startswith("step_"):
            continue
        try:
            group = handle[name]
            if "time" not in group.attrs or any(r not in group for r in required):
                continue
            out.append((float(group.attrs["time"]), name))
        except (KeyError, OSError, RuntimeError):
            continue  # the snapshot in flight when the run was killed
    out.sort()
    return out


class Particles:
    """Particle snapshots: times (T,), ids (N,), species (N,), radius (N,) and the chosen
    vector columns (T, N, 3), rows sorted by id; NaN where a particle is missing."""

    def __init__(self, times, steps, ids, species, radius, columns):
        self.times = times
        self.steps = steps
        self.ids = ids
        self.species = species
        self.radius = radius
        self.columns = columns

    @property
    def position(self):
        return self.columns["position"]

    def index_at(self, time):
        """Index of the snapshot nearest to `time`."""
        return int(np.argmin(np.abs(self.times - time)))

    def __len__(self):
        return len(self.times)


def read_particles(path, columns=("position",)):
    if not os.path.exists(path):
        raise RunError(f"{path}: no such file (the run wrote no particle snapshots)")
    with h5py.File(path, "r") as handle:
        groups = _step_groups(handle, ("id", "species", "radius") + tuple(columns))
        if not groups:
            raise RunError(f"{path}: no complete particle snapshot")
        per_step = []
        all_ids = set()
        for time, name in groups:
            group = handle[name]
            ids = group["id"][()]
            all_ids.update(ids.tolist())
            per_step.append((time, name, ids, group))
        ids = np.array(sorted(all_ids), dtype=np.int64)
        n = len(ids)
        species = np.zeros(n, dtype=np.int32)
        radius = np.full(n, np.nan)
        data = {c: np.full((len(groups), n, 3), np.nan) for c in columns}
        times = np.empty(len(groups))
        steps = np.empty(len(groups), dtype=np.int64)
        for t, (time, name, step_ids, group) in enumerate(per_step):
            times[t] = time
            steps[t] = int(group.attrs["step"]) if "step" in group.attrs else int(name[5:])
            rows = np.searchsorted(ids, step_ids)
            species[rows] = group["species"][()]
            radius[rows] = group["radius"][()]
            for c in columns:
                data[c][t, rows] = group[c][()]
    return Particles(times, steps, ids, species, radius, data)


def read_contacts(path, time):
    """(time, id_a, id_b, force) of the contact list nearest to `time`, or None."""
    with h5py.File(path, "r") as handle:
        groups = _step_groups(handle, ("contacts",))
        if not groups:
            return None
        t, name = min(groups, key=lambda g: abs(g[0] - time))
        rows = handle[name]["contacts"][()]
        return t, rows["id_a"], rows["id_b"], rows["force"]


class Fields:
    def __init__(self, points, cells, times, names):
        self.points = points
        self.cells = cells
        self.times = times
        self.names = names  # group name per time

    def read(self, path, index):
        with h5py.File(path, "r") as handle:
            group = handle[self.names[index]]
            return {c: group[c][()] for c in FIELD_COLUMNS}


def read_fields(path):
    if not os.path.exists(path):
        raise RunError(f"{path}: no such file (the run wrote no field snapshots)")
    with h5py.File(path, "r") as handle:
        points = handle["mesh/points"][()]
        cells = handle["mesh/cells"][()]
        groups = _step_groups(handle, FIELD_COLUMNS)
    if not groups:
        raise RunError(f"{path}: no complete field snapshot")
    return Fields(points, cells, np.array([g[0] for g in groups]), [g[1] for g in groups])


def read_monitor(path):
    """monitor.csv as a dict of column arrays, or None if absent or empty."""
    if not os.path.exists(path):
        return None
    with open(path, encoding="utf-8") as handle:
        header = handle.readline().strip().split(",")
        rows = []
        for line in handle:
            cells = line.strip().split(",")
            if len(cells) > len(header):
                cells = cells[:len(header)]  # rows of a newer version appended to an older file
            if len(cells) != len(header):
                continue  # a row cut short by a killed run
            try:
                rows.append([float(c) for c in cells])
            except ValueError:
                continue
    if not rows:
        return None
    table = np.array(rows)
    return {name: table[:, i] for i, name in enumerate(header)}


class Run:
    """A run folder and what it says about itself."""

    def __init__(self, run_dir):
        if not os.path.isdir(run_dir):
            raise RunError(f"{run_dir}: not a folder")
        self.dir = run_dir
        self.case = self._read_case()
        self._particles = None

    def path(self, name):
        return os.path.join(self.dir, name)

    def _read_case(self):
        if os.path.exists(self.path("case.yaml")):
            return caseyaml.load(self.path("case.yaml"))
        for name in ("particles.h5", "fields.h5"):
            if os.path.exists(self.path(name)):
                try:
                    with h5py.File(self.path(name), "r") as handle:
                        text = handle.attrs["case_yaml"]
                    return caseyaml.loads(text.decode() if isinstance(text, bytes) else text)
                except (KeyError, OSError):
                    pass
        return {}

    @property
    def name(self):
        return self.case.get("name") or os.path.basename(os.path.normpath(self.dir))

    def particles(self):
        if self._particles is None:
            self._particles = read_particles(self.path("particles.h5"))
        return self._particles

    def fields(self):
        return read_fields(self.path("fields.h5"))

    def monitor(self):
        return read_monitor(self.path("monitor.csv"))

    # ---- scene parameters, from the case where it has them
    def _mesh_size(self, key, from_points):
        """The mesh spec's `key` (m), else from_points(the points of fields.h5), else None."""
        spec = (self.case.get("mesh") or {}).get("spec")
        if isinstance(spec, dict) and key in spec:
            return float(spec[key])
        if os.path.exists(self.path("fields.h5")):
            with h5py.File(self.path("fields.h5"), "r") as handle:
                return float(from_points(handle["mesh/points"][()]))
        return None

    def tube_diameter(self):
        diameter = self._mesh_size("diameter",
                                   lambda points: 2.0 * np.hypot(points[:, 0], points[:, 1]).max())
        return DEFAULT_DIAMETER if diameter is None else diameter

    def tube_length(self):
        """The tube's length, m (its top is the top wall of the DEM), or NaN when unknown."""
        length = self._mesh_size("length", lambda points: points[:, 2].max())
        return math.nan if length is None else length

    def tube_area(self):
        return math.pi * self.tube_diameter() ** 2 / 4.0

    def species(self):
        return list(self.case.get("species") or [])

    def species_name(self, kind):
        species = self.species()
        if 1 <= kind <= len(species) and species[kind - 1].get("name"):
            return f"species {kind} ({species[kind - 1]['name']})"
        return f"species {kind}"

    def inlet_velocity(self):
        return float((self.case.get("fluid") or {}).get("inlet_velocity", math.nan))

    def fluid_density(self):
        return float((self.case.get("fluid") or {}).get("density", 1000.0))

    def gravity(self):
        g = self.case.get("gravity") or [0, 0, -9.81]
        return float(np.linalg.norm(np.asarray(g, dtype=float)))

    def flow_start(self):
        """Time the inflow starts (the paper's t = 0): 0, as a run's flow stage starts its clock
        there (the settling stage before it has its own, in settling.csv)."""
        return 0.0

    def species_counts(self):
        return tuple(int(s.get("count", 0)) for s in self.species())
