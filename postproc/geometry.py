"""Sphere geometry: the solid volume of spheres inside horizontal slices, giving solid volume
fraction profiles that are exact for the particle positions (no centre binning)."""

import math

import numpy as np


def sphere_volume(radius):
    return 4.0 / 3.0 * math.pi * np.asarray(radius, dtype=np.float64) ** 3


def volume_below(height, centre, radius):
    """Volume of the sphere(s) (centre z, radius) below the plane z = height (broadcasting)."""
    height = np.asarray(height, dtype=np.float64)
    centre = np.asarray(centre, dtype=np.float64)
    radius = np.asarray(radius, dtype=np.float64)
    u = np.clip(height - (centre - radius), 0.0, 2.0 * radius)  # depth of the cap below
    return math.pi * u * u * (3.0 * radius - u) / 3.0


def slice_volumes(edges, centre, radius):
    """(len(edges)-1, N): solid volume of each sphere between consecutive edges."""
    below = volume_below(np.asarray(edges)[:, None], np.asarray(centre)[None, :],
                         np.asarray(radius)[None, :])
    return np.diff(below, axis=0)


def species_profiles(edges, z, radius, species, area, kinds=(1, 2)):
    """Solid volume fraction of each species in each slice: {kind: array(len(edges)-1)}.
    area: the tube cross-section (the slices are the tube between the edges)."""
    volumes = slice_volumes(edges, z, radius)
    thickness = np.diff(np.asarray(edges, dtype=np.float64))
    out = {}
    for kind in kinds:
        mask = np.asarray(species) == kind
        out[kind] = volumes[:, mask].sum(axis=1) / (area * thickness)
    return out


def hexahedron_volumes(points, cells):
    """Volumes of hexahedra (VTK order) by splitting each into 6 tetrahedra around the
    diagonal 0-6; exact for cells with planar faces, like the extruded tube mesh."""
    p = points[cells]  # (C, 8, 3)
    tets = ((0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6))
    volume = np.zeros(len(cells))
    for a, b, c, d in tets:
        volume += np.einsum("ij,ij->i", p[:, b] - p[:, a],
                            np.cross(p[:, c] - p[:, a], p[:, d] - p[:, a])) / 6.0
    return np.abs(volume)
