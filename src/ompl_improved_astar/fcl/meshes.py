"""
fcl/meshes.py
-------------

Triangle meshes of the FCL worlds: obstacle mesh files read and cut by a
horizontal plane into a planar outline (:func:`load_mesh`,
:func:`section_edges`), and planar geometry extruded back into triangles for
the collision BVH (:func:`extrude_edges`: vertical walls, two triangles per
outline edge; :func:`extrude_rectangles`: closed ``trimesh.creation.box``
boxes, twelve triangles each).
"""

from __future__ import annotations

import importlib.util
import logging
import os
from pathlib import Path

import numpy as np
import trimesh

from .._checks import finite
from ..errors import InputError, MapFileNotFoundError, MapFormatError, MissingDependencyError
from ..typed import ArrayLike, NDArray, Number

log = logging.getLogger(__name__)

__all__ = [
    "MESH_SUFFIXES",
    "load_mesh",
    "section_edges",
    "check_bounds",
    "extrude_edges",
    "extrude_rectangles",
]

#: Mesh file suffixes :func:`load_mesh` reads (``.dae`` needs pycollada).
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".dae")

Soup = tuple[NDArray[np.float64], NDArray[np.int64]]


# -- reading and cutting -------------------------------------------------------------------


def load_mesh(path: str | os.PathLike) -> trimesh.Trimesh:
    """
    Read an obstacle mesh file (``.stl``, ``.obj``, ``.ply``, ``.off``; ``.dae`` with pycollada).

    Raises
    ------
    MapFileNotFoundError
      The file does not exist.
    MissingDependencyError
      A ``.dae`` file and ``pycollada`` is not installed.
    MapFormatError
      Unknown suffix or unreadable file.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise MapFormatError(
            f"{path}: unknown mesh format {suffix!r} (expected one of {', '.join(MESH_SUFFIXES)})"
        )
    if not path.is_file():
        raise MapFileNotFoundError(f"mesh file {str(path)!r} does not exist")
    if suffix == ".dae" and importlib.util.find_spec("collada") is None:
        raise MissingDependencyError(
            f"{path}: reading COLLADA (.dae) meshes needs the package `pycollada` "
            "(pip install pycollada); or convert the mesh to STL, OBJ or PLY"
        )
    try:
        return trimesh.load(str(path), force="mesh", process=False)  # type: ignore[return-value]  # force="mesh" gives a Trimesh; trimesh annotates the base Geometry
    except Exception as exc:  # trimesh raises many types for bad files
        msg = f"{path}: cannot read mesh ({type(exc).__name__}: {exc})"
        raise MapFormatError(msg) from None


def section_edges(
    mesh: trimesh.Trimesh, z: Number = 0.0, *, name: str | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    The outline of a watertight mesh cut by the horizontal plane at height ``z``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
      Watertight (every edge shared by exactly two triangles), so the section
      has a well-defined inside.
    z : float
      Height of the plane; the mesh must cross it.
    name : str, optional
      Label for messages.

    Returns
    -------
    edges : (m, 2, 2) float
      Section outline edges ``[[x0, y0], [x1, y1]]`` (closed loops, unordered).
    xy_bounds : (2, 2) float
      The mesh's x-y bounding box ``[[xmin, ymin], [xmax, ymax]]``.

    Raises
    ------
    MapFormatError
      Not a triangle mesh, empty, non-finite vertices, not watertight, or not crossing ``z``.
    InputError
      ``z`` is not a finite number.
    """
    label = name or "mesh"
    if not isinstance(mesh, trimesh.Trimesh):
        raise MapFormatError(f"{label}: expected a triangle mesh, got {type(mesh).__name__}")
    v = np.asarray(mesh.vertices, dtype=np.float64)
    f = np.asarray(mesh.faces)
    if len(v) == 0 or len(f) == 0:
        raise MapFormatError(f"{label}: the mesh is empty (no triangles)")
    bad = ~np.all(np.isfinite(v), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise MapFormatError(
            f"{label}: {int(bad.sum())} vertices are not finite "
            f"(first: vertex {i} = {v[i].tolist()})"
        )
    z = finite(z, "z")
    m = trimesh.Trimesh(vertices=v, faces=f, process=True, validate=False)
    if not m.is_watertight:
        raise MapFormatError(
            f"{label}: the mesh is not watertight (some edges are not shared by exactly two "
            "triangles), so its cross-section has no well-defined inside"
        )
    zmin, zmax = float(m.bounds[0, 2]), float(m.bounds[1, 2])
    if not (zmin < z < zmax):
        raise MapFormatError(
            f"{label}: the mesh does not cross the plane z = {z:g} "
            f"(its z range is [{zmin:g}, {zmax:g}])"
        )
    zc = z
    if np.any(m.vertices[:, 2] == zc):  # a vertex on the plane: nudge, for a clean section
        zc = z + 1e-9 * max(zmax - zmin, 1.0)
        log.debug("section_edges: %s: plane z = %g meets vertices; cutting at %r", label, z, zc)
    lines = trimesh.intersections.mesh_plane(
        m, plane_normal=[0.0, 0.0, 1.0], plane_origin=[0.0, 0.0, zc]
    )
    edges = np.asarray(lines, dtype=np.float64).reshape(-1, 2, 3)[:, :, :2]
    edges = edges[np.any(edges[:, 0] != edges[:, 1], axis=1)]
    if len(edges) == 0:
        raise MapFormatError(f"{label}: the mesh does not cross the plane z = {z:g}")
    xy = np.array([m.bounds[0, :2], m.bounds[1, :2]], dtype=np.float64)
    return edges, xy


def check_bounds(bounds: ArrayLike) -> NDArray[np.float64]:
    """``bounds`` as a (2, 2) float array ``[[xmin, ymin], [xmax, ymax]]`` with max > min."""
    b = np.asarray(bounds, dtype=np.float64)
    if b.shape != (2, 2) or not np.all(np.isfinite(b)) or not np.all(b[1] > b[0]):
        raise InputError(
            "`bounds` must be [[xmin, ymin], [xmax, ymax]] with max > min, "
            f"got {np.asarray(bounds).tolist()!r}"
        )
    return b


# -- extrusion -----------------------------------------------------------------------------

_BOX_TEMPLATE: Soup | None = None


def _box_template() -> Soup:
    global _BOX_TEMPLATE
    if _BOX_TEMPLATE is None:
        b = trimesh.creation.box(bounds=[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
        _BOX_TEMPLATE = (
            np.asarray(b.vertices, dtype=np.float64),
            np.asarray(b.faces, dtype=np.int64),
        )
    return _BOX_TEMPLATE


def extrude_rectangles(rects: NDArray[np.float64], z0: float, z1: float) -> Soup:
    """(k, 4) rectangles -> ``trimesh.creation.box`` boxes: (8k, 3) vertices, (12k, 3) faces."""
    v, f = _box_template()
    k = len(rects)
    lo = np.column_stack([rects[:, 0], rects[:, 1], np.full(k, z0)])
    hi = np.column_stack([rects[:, 2], rects[:, 3], np.full(k, z1)])
    verts = (lo[:, None, :] + v[None] * (hi - lo)[:, None, :]).reshape(-1, 3)
    faces = (f[None] + len(v) * np.arange(k)[:, None, None]).reshape(-1, 3)
    return verts, faces


def extrude_edges(edges: NDArray[np.float64], z0: float, z1: float) -> Soup:
    """(m, 2, 2) outline edges -> vertical walls: vertices (4m, 3), faces (2m, 3)."""
    m = len(edges)
    a, b = edges[:, 0], edges[:, 1]
    verts = np.empty((m, 4, 3))
    verts[:, 0, :2], verts[:, 0, 2] = a, z0
    verts[:, 1, :2], verts[:, 1, 2] = b, z0
    verts[:, 2, :2], verts[:, 2, 2] = b, z1
    verts[:, 3, :2], verts[:, 3, 2] = a, z1
    base = 4 * np.arange(m)[:, None]
    faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=0).astype(np.int64, copy=False)
    return verts.reshape(-1, 3), faces
