"""
collision.py
------------

FCL collision worlds for a planar robot. Obstacles are 2-D regions extruded
into vertical prisms and held in one ``fcl.BVHModel`` that is built once and
reused for every query:

* from an :class:`~ompl_improved_astar.grid.OccupancyGrid`
  (:meth:`FclWorld.from_grid`): the obstacles' outline, collinear pieces
  merged, extruded into vertical walls (two triangles per outline edge); or,
  with ``walls=False``, the obstacle cells merged into few rectangles (run
  merging), each extruded with ``trimesh.creation.box``. Either way the
  triangle count grows with the obstacles' outline, not their area;
* from a triangle mesh file (STL, OBJ, PLY; COLLADA ``.dae`` with ``pycollada``)
  cut by the horizontal plane ``z`` (:meth:`FclWorld.from_mesh`): the section
  outline is extruded into vertical walls (two triangles per outline edge).

Queries (all exact, none sampled): a disc robot of radius r at a point
(:meth:`FclWorld.point_free`), the straight motion of the disc between two
points as its swept volume (:meth:`FclWorld.segment_free`: an ``fcl.Capsule``
along the segment for r > 0, a zero-thickness ``fcl.Box`` for r = 0), and the
distance to the nearest obstacle (:meth:`FclWorld.clearance`).

Semantics (the same as the grid line of sight of :mod:`.search`):

* obstacles are *open*: touching an obstacle from outside is free;
* the area outside the world's bounds is an obstacle (the world carries
  walls just outside its bounds, so a disc may not overhang them);
* a grid world reproduces the grid's blocked set (interior of the union of
  the obstacle squares, plus corners shared by two diagonally touching
  obstacle cells) shrunk by ``GRID_EPS`` cells, so that FCL never reports a
  mere touch; verdicts can differ from the grid only for motions that pass
  within ``GRID_EPS`` cells of an obstacle's boundary without entering it.

FCL BVH models are triangle *surfaces*: a robot strictly inside an obstacle
touches no triangle. Every query therefore also asks whether the robot's
reference point lies inside an obstacle (the grid itself for grid worlds, an
even-odd test on the section outline for mesh worlds); with the surface test
this is exact, because a connected swept volume that meets no boundary lies
entirely inside or entirely outside the obstacles.

Thread safety: a world's geometry is immutable after construction; the FCL
probe objects each query mutates are per thread (``threading.local``), so
one world can be queried from several threads.
"""

from __future__ import annotations

import importlib.util
import logging
import math
import os
import threading
import time
import weakref
from pathlib import Path

import fcl
import numpy as np
import trimesh

from . import _core
from .errors import (
    InputError,
    MapFileNotFoundError,
    MapFormatError,
    MissingDependencyError,
)
from .grid import OccupancyGrid
from .typed import ArrayLike, NDArray, Number

log = logging.getLogger(__name__)

__all__ = [
    "FclWorld",
    "FclSegmentChecker",
    "make_segment_checker",
    "MissingDependencyError",
    "MESH_SUFFIXES",
    "BACKENDS",
    "GRID_EPS",
    "grid_rectangles",
    "grid_outline",
    "convex_pieces",
    "grown_hull",
]

#: How far (in cells) grid obstacles are shrunk so that touching is never reported.
GRID_EPS = 1e-5
#: Points within this many internal units (cells for grids) outside the bounds count as on them.
BOUNDS_TOL = 1e-9
#: Mesh file suffixes :meth:`FclWorld.from_mesh` reads (``.dae`` needs pycollada).
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".dae")
#: Segment-checker backends of :func:`make_segment_checker`.
BACKENDS = ("grid", "fcl")


# -- geometry builders --------------------------------------------------------------------


def _refined_blocked(occ: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """
    The grid's blocked set as a refined (2R+5, 2C+5) bool image of a padded grid.

    The grid is padded with one ring of obstacle cells (outside = obstacle).
    Refined index ``2k`` is the grid line ``k`` of the padded grid (an
    ``2 eps`` wide strip), index ``2k+1`` the interior of cell ``k``; so
    element ``[2r+1, 2c+1]`` is a cell, ``[2r+1, 2c]`` a vertical edge,
    ``[2r, 2c+1]`` a horizontal edge and ``[2r, 2c]`` a lattice point. An edge
    is blocked iff both its cells are obstacles, a lattice point iff two
    diagonally opposite cells around it are.
    """
    rows, cols = occ.shape
    pad = np.ones((rows + 2, cols + 2), dtype=bool)
    pad[1:-1, 1:-1] = occ
    f = np.zeros((2 * (rows + 2) + 1, 2 * (cols + 2) + 1), dtype=bool)
    f[1::2, 1::2] = pad
    f[1::2, 2:-1:2] = pad[:, :-1] & pad[:, 1:]
    f[2:-1:2, 1::2] = pad[:-1, :] & pad[1:, :]
    a, b, c, d = pad[:-1, :-1], pad[:-1, 1:], pad[1:, :-1], pad[1:, 1:]
    f[2:-1:2, 2:-1:2] = (a & d) | (b & c)
    return f


def _merge_runs(image: NDArray[np.bool_]) -> NDArray[np.int64]:
    """
    Cover the True pixels of a bool image by disjoint rectangles (run merging).

    Each row's maximal runs are found with numpy; a run with the same column
    extent as a run of the previous row extends that rectangle.

    Returns
    -------
    (k, 4) int
      Inclusive pixel ranges ``[col0, col1, row0, row1]``.
    """
    rows = image.shape[0]
    out: list[tuple[int, int, int, int]] = []
    open_: dict[tuple[int, int], int] = {}
    padded = np.zeros((rows, image.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = image
    d = np.diff(padded, axis=1)
    starts_r, starts_c = np.nonzero(d == 1)
    ends_r, ends_c = np.nonzero(d == -1)
    # runs come out row-major, so starts and ends pair up in order
    bounds = np.searchsorted(starts_r, np.arange(rows + 1))
    sc, ec = starts_c.tolist(), (ends_c - 1).tolist()
    for r in range(rows):
        new: dict[tuple[int, int], int] = {}
        for i in range(bounds[r], bounds[r + 1]):
            key = (sc[i], ec[i])
            new[key] = open_.pop(key, r)
        for (c0, c1), r0 in open_.items():
            out.append((c0, c1, r0, r - 1))
        open_ = new
    for (c0, c1), r0 in open_.items():
        out.append((c0, c1, r0, rows - 1))
    del ends_r
    return np.array(out, dtype=np.int64).reshape(-1, 4)


def _refined_to_units(idx: NDArray[np.int64], upper: bool, eps: float) -> NDArray[np.float64]:
    """Refined indices -> cell-unit coordinates of the padded grid, minus the 1-cell pad."""
    half = idx // 2
    even = idx % 2 == 0
    if upper:
        v = np.where(even, half + eps, half + 1 - eps)
    else:
        v = np.where(even, half - eps, half + eps)
    return v - 1.0


def grid_rectangles(
    occupied: ArrayLike, eps: float = GRID_EPS, border: bool = True
) -> NDArray[np.float64]:
    """
    Few rectangles whose union is a grid's blocked set shrunk by ``eps``.

    Parameters
    ----------
    occupied : (rows, cols) bool
      Obstacle cells, indexed [row, col].
    eps : float
      Shrink distance in cells, ``0 < eps < 0.25``.
    border : bool
      Include the one-cell obstacle frame around the grid (outside = obstacle).

    Returns
    -------
    (k, 4) float, cell units
      ``[xmin, ymin, xmax, ymax]`` per rectangle (x = col, y = row).
    """
    r = _merge_runs(_blocked_image(occupied, border))
    return np.stack(
        [
            _refined_to_units(r[:, 0], False, eps),
            _refined_to_units(r[:, 2], False, eps),
            _refined_to_units(r[:, 1], True, eps),
            _refined_to_units(r[:, 3], True, eps),
        ],
        axis=1,
    )


def _runs(mask: NDArray[np.bool_]) -> tuple[NDArray[np.int64], ...]:
    """Maximal runs of True along each row of a 2-D mask: (row, first col, last col)."""
    padded = np.zeros((mask.shape[0], mask.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    d = np.diff(padded, axis=1)
    rows, c0 = np.nonzero(d == 1)
    _, c1 = np.nonzero(d == -1)
    return rows, c0, c1 - 1


def _blocked_image(occupied: ArrayLike, border: bool) -> NDArray[np.bool_]:
    f = _refined_blocked(np.asarray(occupied, dtype=bool))
    if not border:
        f[:3, :] = False
        f[-3:, :] = False
        f[:, :3] = False
        f[:, -3:] = False
    return f


def grid_outline(
    occupied: ArrayLike, eps: float = GRID_EPS, border: bool = True
) -> NDArray[np.float64]:
    """
    The outline of a grid's blocked set shrunk by ``eps``, as few axis-aligned edges.

    Collinear boundary pieces are merged into one edge, so the edge count is
    the number of straight pieces of the obstacles' outline (independent of
    their area). Parameters as for :func:`grid_rectangles`.

    Returns
    -------
    (m, 2, 2) float, cell units
      Edge end points ``[[x0, y0], [x1, y1]]``.
    """
    f = _blocked_image(occupied, border)
    out = []
    for img, swap in ((f, False), (np.ascontiguousarray(f.T), True)):
        # boundaries between refined rows i and i+1 of img, merged along the row
        r, c0, c1 = _runs(img[:-1, :] != img[1:, :])
        at = _refined_to_units(r, True, eps)
        a = _refined_to_units(c0, False, eps)
        b = _refined_to_units(c1, True, eps)
        e = np.stack([np.column_stack([a, at]), np.column_stack([b, at])], axis=1)
        out.append(e[:, :, ::-1] if swap else e)
    return np.concatenate(out, axis=0)


_BOX_TEMPLATE: tuple[NDArray[np.float64], NDArray[np.int64]] | None = None


def _box_template() -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    global _BOX_TEMPLATE
    if _BOX_TEMPLATE is None:
        b = trimesh.creation.box(bounds=[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
        _BOX_TEMPLATE = (
            np.asarray(b.vertices, dtype=np.float64),
            np.asarray(b.faces, dtype=np.int64),
        )
    return _BOX_TEMPLATE


def _extrude_rectangles(rects: NDArray[np.float64], z0: float, z1: float):
    """(k, 4) rectangles -> ``trimesh.creation.box`` boxes: (8k, 3) vertices, (12k, 3) faces."""
    v, f = _box_template()
    k = len(rects)
    lo = np.column_stack([rects[:, 0], rects[:, 1], np.full(k, z0)])
    hi = np.column_stack([rects[:, 2], rects[:, 3], np.full(k, z1)])
    verts = (lo[:, None, :] + v[None] * (hi - lo)[:, None, :]).reshape(-1, 3)
    faces = (f[None] + len(v) * np.arange(k)[:, None, None]).reshape(-1, 3)
    return verts, faces


def _extrude_edges(edges: NDArray[np.float64], z0: float, z1: float):
    """(m, 2, 2) outline edges -> vertical walls: vertices (4m, 3), faces (2m, 3)."""
    m = len(edges)
    a, b = edges[:, 0], edges[:, 1]
    verts = np.empty((m, 4, 3))
    verts[:, 0, :2], verts[:, 0, 2] = a, z0
    verts[:, 1, :2], verts[:, 1, 2] = b, z0
    verts[:, 2, :2], verts[:, 2, 2] = b, z1
    verts[:, 3, :2], verts[:, 3, 2] = a, z1
    base = 4 * np.arange(m)[:, None]
    faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=0)
    return verts.reshape(-1, 3), faces


def _bvh(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> fcl.CollisionObject:
    """One fcl.BVHModel (OBBRSS) over a triangle soup, as a CollisionObject at the identity."""
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(faces))
    model.addSubModel(
        np.ascontiguousarray(vertices, dtype=np.float64),
        np.ascontiguousarray(faces, dtype=np.int32),
    )
    model.endModel()
    return fcl.CollisionObject(model, fcl.Transform())


def _frame_rectangles(lo: NDArray[np.float64], hi: NDArray[np.float64], width: float) -> NDArray:
    """Four rectangles framing the box [lo, hi] from outside (touching it)."""
    (x0, y0), (x1, y1), w = lo, hi, width
    return np.array(
        [
            [x0 - w, y0 - w, x1 + w, y0],
            [x0 - w, y1, x1 + w, y1 + w],
            [x0 - w, y0, x0, y1],
            [x1, y0, x1 + w, y1],
        ]
    )


class _EvenOdd:
    """Point-in-region by the even-odd rule on a set of closed outline edges, binned by y."""

    def __init__(self, edges: NDArray[np.float64]):
        e = np.asarray(edges, dtype=np.float64).reshape(-1, 2, 2)
        self.ax, self.ay = e[:, 0, 0], e[:, 0, 1]
        self.bx, self.by = e[:, 1, 0], e[:, 1, 1]
        dy = self.by - self.ay
        with np.errstate(divide="ignore", invalid="ignore"):
            self.slope = np.where(dy != 0, (self.bx - self.ax) / dy, 0.0)
        m = len(e)
        if m == 0:
            self.y0, self.h, self.nb = 0.0, 1.0, 0
            return
        ylo, yhi = np.minimum(self.ay, self.by), np.maximum(self.ay, self.by)
        self.y0, self.y1 = float(ylo.min()), float(yhi.max())
        self.nb = max(1, int(math.sqrt(m)))
        self.h = (self.y1 - self.y0) / self.nb or 1.0
        # one bin of slack on each side so rounding at bin borders never drops an edge
        b0 = np.clip(np.floor((ylo - self.y0) / self.h).astype(np.int64) - 1, 0, self.nb - 1)
        b1 = np.clip(np.floor((yhi - self.y0) / self.h).astype(np.int64) + 1, 0, self.nb - 1)
        counts = b1 - b0 + 1
        idx = np.repeat(np.arange(m), counts)
        offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        bins = np.repeat(b0, counts) + offs
        order = np.argsort(bins, kind="stable")
        self.members = idx[order]
        self.starts = np.searchsorted(bins[order], np.arange(self.nb + 1))

    def __call__(self, x: float, y: float) -> bool:
        if self.nb == 0 or not (self.y0 <= y <= self.y1):
            return False
        b = min(int((y - self.y0) / self.h), self.nb - 1)
        e = self.members[self.starts[b] : self.starts[b + 1]]
        ay, by = self.ay[e], self.by[e]
        cross = (ay > y) != (by > y)
        xi = self.ax[e] + (y - ay) * self.slope[e]
        return bool(np.count_nonzero(cross & (x < xi)) % 2)


def _convex_hull(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """CCW convex hull (monotone chain) of (n, 2) points; 1 or 2 points for degenerate input."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    pts = pts[keep]
    if len(pts) <= 2:
        return pts
    seq = pts.tolist()

    def half(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(seq), half(seq[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    return hull if len(hull) >= 2 else pts[[0, -1]]


_OCTAGON = np.array([[math.cos(a), math.sin(a)] for a in np.arange(8) * math.pi / 4])
_OCTAGON /= math.cos(math.pi / 8)  # circumscribes the unit disc


def grown_hull(points: ArrayLike, d: float) -> NDArray[np.float64]:
    """
    A CCW convex polygon containing the convex hull of ``points`` grown by a disc of radius ``d``.

    The hull's edges are pushed out by ``d`` (mitre joins); degenerate hulls
    (a point or a segment) get an octagon circumscribing the disc at each end.
    """
    hull = _convex_hull(points)
    if d <= 0.0:
        return hull
    if len(hull) < 3:
        return _convex_hull((hull[:, None, :] + d * _OCTAGON[None]).reshape(-1, 2))
    e = np.roll(hull, -1, axis=0) - hull
    # outward normals of a CCW hull
    n = np.column_stack([e[:, 1], -e[:, 0]]) / np.linalg.norm(e, axis=1)[:, None]
    n_prev = np.roll(n, 1, axis=0)
    return hull + d * (n_prev + n) / (1.0 + np.sum(n_prev * n, axis=1))[:, None]


def _signed_area(poly: NDArray[np.float64]) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _crossing_edges(p: NDArray[np.float64]) -> tuple[int, int] | None:
    """The first pair of non-adjacent polygon edges that touch or cross, or None (O(n^2))."""
    n = len(p)

    def orient(a, b, c):
        v = float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        return (v > 0) - (v < 0)

    def on(a, b, c):  # c on segment a-b, given collinear
        return (min(a[0], b[0]) <= c[0] <= max(a[0], b[0])
                and min(a[1], b[1]) <= c[1] <= max(a[1], b[1]))

    for i in range(n):
        a, b = p[i], p[(i + 1) % n]
        for j in range(i + 1, n):
            if j == i or (j + 1) % n == i or j == (i + 1) % n:
                continue
            c, d = p[j], p[(j + 1) % n]
            o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
            if (o1 != o2 and o3 != o4) or (o1 == 0 and on(a, b, c)) or (o2 == 0 and on(a, b, d)) \
                    or (o3 == 0 and on(c, d, a)) or (o4 == 0 and on(c, d, b)):
                return i, j
    return None


def convex_pieces(polygon: ArrayLike) -> list[NDArray[np.float64]]:
    """
    Split a simple polygon into convex pieces (itself if convex, else ear-clipped triangles).

    Parameters
    ----------
    polygon : (n, 2) float
      Vertices in order (either orientation), n >= 3, no self-intersections.

    Returns
    -------
    list of (k, 2) float
      CCW convex polygons whose union is the polygon.
    """
    p = np.asarray(polygon, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
        raise InputError(f"a polygon needs (n, 2) vertices with n >= 3, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise InputError("polygon vertices must be finite")
    area = _signed_area(p)
    if area == 0.0:
        raise InputError("polygon has zero area")
    bad = _crossing_edges(p)
    if bad is not None:
        raise InputError(f"polygon is not simple: edges {bad[0]} and {bad[1]} cross")
    if area < 0:
        p = p[::-1]
    e1 = np.roll(p, -1, axis=0) - p
    e2 = np.roll(e1, -1, axis=0)
    turns = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    if np.all(turns >= 0):
        return [p]
    # ear clipping, O(n^2): fine for robot footprints
    idx = list(range(len(p)))
    tris: list[NDArray[np.float64]] = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    guard = 0
    while len(idx) > 3 and guard < 10 * len(p) ** 2:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = p[i0], p[i1], p[i2]
            if cross(a, b, c) <= 0:
                continue
            if any(
                cross(a, b, p[m]) >= 0 and cross(b, c, p[m]) >= 0 and cross(c, a, p[m]) >= 0
                for m in idx if m not in (i0, i1, i2)
            ):
                continue
            tris.append(np.array([a, b, c]))
            idx.pop(k)
            break
        else:
            raise InputError("polygon is not simple (ear clipping found no ear)")
    tris.append(p[idx])
    return tris


# -- the world ----------------------------------------------------------------------------


class _Probes(threading.local):
    """Per-thread FCL probe geometries and objects, mutated by each query."""

    def __init__(self, half_height: float, z_mid: float):
        self.box = fcl.Box(1.0, 0.0, half_height)
        self.box_obj = fcl.CollisionObject(self.box, fcl.Transform())
        self.capsule = fcl.Capsule(1.0, 1.0)
        self.capsule_obj = fcl.CollisionObject(self.capsule, fcl.Transform())
        self.sphere = fcl.Sphere(1.0)
        self.sphere_obj = fcl.CollisionObject(self.sphere, fcl.Transform())
        self.centre = np.array([0.0, 0.0, z_mid])  # scratch vectors (python-fcl copies them)
        self.side = np.array([1.0, 0.0, half_height])


def _check_radius(radius, what: str = "radius") -> float:
    try:
        r = float(radius)
    except (TypeError, ValueError):
        raise InputError(f"`{what}` must be a number >= 0, got {radius!r}") from None
    if not math.isfinite(r) or r < 0.0:
        raise InputError(f"`{what}` must be a finite number >= 0, got {radius!r}")
    return r


_GRID_CACHE: dict[tuple[int, float, bool], tuple[weakref.ref, FclWorld]] = {}


class FclWorld:
    """
    A planar obstacle world for FCL queries (use :meth:`from_grid` or :meth:`from_mesh`).

    Internally the world is in *internal units* ``u = (p - offset) / scale``
    (cell units for grid worlds, so FCL tolerances are relative to a cell);
    every public method takes and returns world metres.

    Attributes
    ----------
    bounds : (2, 2) float, metres
      ``[[xmin, ymin], [xmax, ymax]]``; outside is an obstacle.
    height : float, metres
      Extrusion height of the obstacle prisms (only visible in :attr:`mesh`).
    triangles : int
      Triangles in the collision BVH (obstacles and the bounding frame).
    build_time_s : float
      Seconds spent building the geometry and the BVH.
    name : str or None
      Source label (grid or file name) for messages.
    """

    def __init__(
        self,
        vertices: NDArray[np.float64],
        faces: NDArray[np.int64],
        bounds_units: NDArray[np.float64],
        inside,
        *,
        scale: float = 1.0,
        offset: ArrayLike = (0.0, 0.0),
        z_units: tuple[float, float] = (0.0, 1.0),
        height: float = 1.0,
        name: str | None = None,
        rectangles: NDArray[np.float64] | None = None,
        obstacle_geometry=None,
        eps_units: float = 0.0,
        build_time_s: float = 0.0,
    ):
        self._scale = float(scale)
        self._offset = np.asarray(offset, dtype=np.float64)
        self._ox, self._oy = float(self._offset[0]), float(self._offset[1])
        self._lo = np.asarray(bounds_units[0], dtype=np.float64)
        self._hi = np.asarray(bounds_units[1], dtype=np.float64)
        # closed bounds with the grid's snap tolerance (within BOUNDS_TOL units counts as on them)
        self._bx0, self._by0 = float(self._lo[0]) - BOUNDS_TOL, float(self._lo[1]) - BOUNDS_TOL
        self._bx1, self._by1 = float(self._hi[0]) + BOUNDS_TOL, float(self._hi[1]) + BOUNDS_TOL
        self._inside = inside
        self._z0, self._z1 = z_units
        self._zmid = 0.5 * (self._z0 + self._z1)
        self._vertices = vertices
        self._faces = faces
        self._world = _bvh(vertices, faces)
        self._obstacle_geometry = obstacle_geometry  # callable -> (verts, faces) without the frame
        self._world_no_border: fcl.CollisionObject | None = None
        self._probes = _Probes(0.5 * (self._z1 - self._z0), self._zmid)
        self._eps = float(eps_units)
        self.height = float(height)
        self.name = name
        self._rect_source = None  # grid worlds: the occupancy array, for the lazy `rectangles`
        self._rectangles = rectangles
        self.triangles = int(len(faces))
        self.build_time_s = float(build_time_s)

    # -- constructors ---------------------------------------------------------------------

    @classmethod
    def from_grid(
        cls, grid: OccupancyGrid, height: Number = 1.0, *, walls: bool = True, cache: bool = True
    ) -> FclWorld:
        """
        The extruded obstacles of an occupancy grid (built once per grid and height, then cached).

        The grid's blocked set (shrunk by ``GRID_EPS``, with a one-cell obstacle
        frame outside the grid) is extruded to ``height`` and put into one
        ``fcl.BVHModel``: by default as its outline's vertical walls
        (:func:`grid_outline`, collinear pieces merged, two triangles each);
        with ``walls=False`` as closed boxes (``trimesh.creation.box``) over
        merged rectangles (:func:`grid_rectangles`, 12 triangles each). Both give
        the same verdicts; walls need ~5x fewer triangles.

        Parameters
        ----------
        grid : OccupancyGrid
          The map (not inflated: FCL queries take the robot radius themselves).
        height : float, metres
          Extrusion height, > 0 (cosmetic: queries are planar).
        walls : bool
          Outline walls (default) or closed boxes.
        cache : bool
          Reuse the world built earlier for the same grid object, height and ``walls``.
        """
        if not isinstance(grid, OccupancyGrid):
            raise InputError(f"`grid` must be an OccupancyGrid, got {type(grid).__name__}")
        height = float(height)
        if not math.isfinite(height) or height <= 0.0:
            raise InputError(f"`height` must be a finite number > 0, got {height!r}")
        key = (id(grid), height, bool(walls))
        if cache:
            hit = _GRID_CACHE.get(key)
            if hit is not None and hit[0]() is grid:
                return hit[1]
        world = cls._build_grid(grid, height, walls)
        if cache:
            _GRID_CACHE[key] = (weakref.ref(grid), world)
            weakref.finalize(grid, _GRID_CACHE.pop, key, None)
        return world

    @classmethod
    def _build_grid(cls, grid: OccupancyGrid, height: float, walls: bool = True) -> FclWorld:
        t0 = time.perf_counter()
        occ = grid.occupied
        zt = height / grid.resolution
        if walls:
            verts, faces = _extrude_edges(grid_outline(occ, GRID_EPS, border=True), 0.0, zt)
        else:
            verts, faces = _extrude_rectangles(grid_rectangles(occ, GRID_EPS, border=True), 0.0, zt)
        u8 = grid.occupied_u8

        def inside(x: float, y: float) -> bool:
            return not _core.point_free(u8, x, y)

        def obstacles_only():
            if walls:
                return _extrude_edges(grid_outline(occ, GRID_EPS, border=False), 0.0, zt)
            return _extrude_rectangles(grid_rectangles(occ, GRID_EPS, border=False), 0.0, zt)

        bounds = np.array([[0.0, 0.0], [float(grid.cols), float(grid.rows)]])
        world = cls(
            verts, faces, bounds, inside,
            scale=grid.resolution, offset=grid.origin, z_units=(0.0, zt), height=height,
            name=grid.name, obstacle_geometry=obstacles_only, eps_units=GRID_EPS,
        )
        world._rect_source = occ
        world.build_time_s = time.perf_counter() - t0
        log.debug(
            "FclWorld: %s: %d triangles in %.3f s",
            grid.name or "grid", world.triangles, world.build_time_s,
        )
        return world

    @classmethod
    def from_mesh(
        cls,
        path: str | os.PathLike,
        z: Number = 0.0,
        *,
        bounds: ArrayLike | None = None,
        height: Number = 1.0,
    ) -> FclWorld:
        """
        A planar world from an obstacle mesh file cut by the plane at height ``z``.

        Parameters
        ----------
        path : str or path
          ``.stl``, ``.obj``, ``.ply``, ``.off``, or ``.dae`` (needs ``pycollada``).
          The mesh must be watertight (every edge shared by exactly two
          triangles), so its cross-section has a well-defined inside.
        z : float, metres
          Height of the planning plane; the mesh must cross it.
        bounds : (2, 2) float, metres, optional
          ``[[xmin, ymin], [xmax, ymax]]`` of the workspace; default: the
          mesh's x-y bounding box.
        height : float, metres
          Thickness of the extruded section walls (cosmetic).

        Raises
        ------
        MapFileNotFoundError
          The file does not exist.
        MissingDependencyError
          A ``.dae`` file and ``pycollada`` is not installed.
        MapFormatError
          Unreadable, empty, non-watertight, NaN vertices, or not crossing ``z``.
        """
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in MESH_SUFFIXES:
            raise MapFormatError(
                f"{path}: unknown mesh format {suffix!r} "
                f"(expected one of {', '.join(MESH_SUFFIXES)})"
            )
        if not path.is_file():
            raise MapFileNotFoundError(f"mesh file {str(path)!r} does not exist")
        if suffix == ".dae" and importlib.util.find_spec("collada") is None:
            raise MissingDependencyError(
                f"{path}: reading COLLADA (.dae) meshes needs the package `pycollada` "
                "(pip install pycollada); or convert the mesh to STL, OBJ or PLY"
            )
        try:
            mesh = trimesh.load(str(path), force="mesh", process=False)
        except Exception as exc:  # trimesh raises many types for bad files
            msg = f"{path}: cannot read mesh ({type(exc).__name__}: {exc})"
            raise MapFormatError(msg) from None
        return cls.from_trimesh(mesh, z, bounds=bounds, height=height, name=str(path))

    @classmethod
    def from_trimesh(
        cls,
        mesh: trimesh.Trimesh,
        z: Number = 0.0,
        *,
        bounds: ArrayLike | None = None,
        height: Number = 1.0,
        name: str | None = None,
    ) -> FclWorld:
        """The planar world of a ``trimesh.Trimesh`` cut at height ``z`` (see :meth:`from_mesh`)."""
        t0 = time.perf_counter()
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
        try:
            z = float(z)
        except (TypeError, ValueError):
            raise InputError(f"`z` must be a number, got {z!r}") from None
        if not math.isfinite(z):
            raise InputError(f"`z` must be finite, got {z!r}")
        height = float(height)
        if not math.isfinite(height) or height <= 0.0:
            raise InputError(f"`height` must be a finite number > 0, got {height!r}")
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
            log.debug("FclWorld: %s: plane z = %g meets vertices; cutting at %r", label, z, zc)
        lines = trimesh.intersections.mesh_plane(
            m, plane_normal=[0.0, 0.0, 1.0], plane_origin=[0.0, 0.0, zc]
        )
        edges = np.asarray(lines, dtype=np.float64).reshape(-1, 2, 3)[:, :, :2]
        edges = edges[np.any(edges[:, 0] != edges[:, 1], axis=1)]
        if len(edges) == 0:
            raise MapFormatError(f"{label}: the mesh does not cross the plane z = {z:g}")
        if bounds is None:
            lo, hi = m.bounds[0, :2].astype(np.float64), m.bounds[1, :2].astype(np.float64)
        else:
            b = np.asarray(bounds, dtype=np.float64)
            if b.shape != (2, 2) or not np.all(np.isfinite(b)) or not np.all(b[1] > b[0]):
                raise InputError(
                    "`bounds` must be [[xmin, ymin], [xmax, ymax]] with max > min, "
                    f"got {np.asarray(bounds).tolist()!r}"
                )
            lo, hi = b[0], b[1]
        # internal units: metres relative to the lower-left bound, walls around the plane
        off = lo
        e = edges - off
        hi_u = hi - off
        extent = float(max(hi_u))
        zt = height
        frame = _frame_rectangles(np.zeros(2), hi_u, max(extent * 0.01, 1e-3))
        wv, wf = _extrude_edges(e, 0.0, zt)
        fv, ff = _extrude_rectangles(frame, 0.0, zt)
        verts = np.vstack([wv, fv])
        faces = np.vstack([wf, ff + len(wv)])
        even_odd = _EvenOdd(e)
        world = cls(
            verts, faces, np.array([np.zeros(2), hi_u]), even_odd,
            scale=1.0, offset=off, z_units=(0.0, zt), height=height, name=label,
            obstacle_geometry=lambda: _extrude_edges(e, 0.0, zt),
        )
        world._plane_z = z
        world.build_time_s = time.perf_counter() - t0
        log.debug(
            "FclWorld: %s: %d outline edges at z = %g, %d triangles",
            label, len(e), z, world.triangles,
        )
        return world

    # -- properties -----------------------------------------------------------------------

    @property
    def rectangles(self) -> NDArray[np.float64] | None:
        """(k, 4) float, metres: a grid world's merged, shrunk obstacle rectangles (else None)."""
        if self._rectangles is None and self._rect_source is not None:
            self._rectangles = grid_rectangles(self._rect_source, GRID_EPS, border=True)
        if self._rectangles is None:
            return None
        return self._rectangles * self._scale + np.tile(self._offset, 2)

    @property
    def bounds(self) -> NDArray[np.float64]:
        """(2, 2) float, metres: [[xmin, ymin], [xmax, ymax]]."""
        return np.array([self._lo, self._hi]) * self._scale + self._offset

    @property
    def mesh(self) -> trimesh.Trimesh:
        """
        The obstacles as a ``trimesh.Trimesh`` in world metres (z from 0 to ``height``):
        closed boxes for grid worlds, the section walls for mesh worlds.
        """
        if self.rectangles is not None:
            v, f = _extrude_rectangles(self.rectangles, 0.0, self.height)
            return trimesh.Trimesh(vertices=v, faces=f, process=False)
        v = self._vertices.copy()
        v[:, :2] = v[:, :2] * self._scale + self._offset
        v[:, 2] = (v[:, 2] - self._z0) / (self._z1 - self._z0) * self.height
        return trimesh.Trimesh(vertices=v, faces=self._faces, process=False)

    def __repr__(self) -> str:
        (x0, y0), (x1, y1) = self.bounds
        return (
            f"<FclWorld {self.name!r} [{x0:g}, {x1:g}] x [{y0:g}, {y1:g}] m, "
            f"{self.triangles} triangles>"
        )

    # -- queries (world metres) -------------------------------------------------------------

    def contains(self, p: ArrayLike) -> bool:
        """True iff the world point lies in the world's closed bounds."""
        x = (float(p[0]) - self._ox) / self._scale
        y = (float(p[1]) - self._oy) / self._scale
        return self._bx0 <= x <= self._bx1 and self._by0 <= y <= self._by1

    def inside_obstacle(self, p: ArrayLike) -> bool:
        """True iff the world point lies inside an obstacle or outside the bounds."""
        x = (float(p[0]) - self._ox) / self._scale
        y = (float(p[1]) - self._oy) / self._scale
        if not (self._bx0 <= x <= self._bx1 and self._by0 <= y <= self._by1):
            return True
        return self._inside(x, y)

    def point_free(self, p: ArrayLike, radius: Number = 0.0) -> bool:
        """
        True iff a disc of ``radius`` metres centred at the world point ``p`` is free.

        Raises
        ------
        InputError
          ``radius`` < 0 or not finite.
        """
        return self._point_free(float(p[0]), float(p[1]), _check_radius(radius) / self._scale)

    def segment_free(self, p: ArrayLike, q: ArrayLike, radius: Number = 0.0) -> bool:
        """
        True iff a disc of ``radius`` metres moving straight from ``p`` to ``q`` stays free.

        Exact: the swept volume (a capsule along the segment, a zero-thickness
        box for radius 0) is tested against the obstacle BVH, and the start
        against the obstacles' inside.
        """
        return self._segment_free(
            float(p[0]), float(p[1]), float(q[0]), float(q[1]), _check_radius(radius) / self._scale
        )

    def segments_free(self, P: ArrayLike, Q: ArrayLike, radius: Number = 0.0) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, True = the disc's straight motion is free."""
        P = np.atleast_2d(np.asarray(P, dtype=np.float64))
        Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
        if P.shape != Q.shape or P.ndim != 2 or P.shape[1] != 2:
            raise InputError(f"`P` and `Q` must both be (m, 2) arrays, got {P.shape} and {Q.shape}")
        r = _check_radius(radius) / self._scale
        f = self._segment_free
        return np.fromiter(
            (f(a, b, c, d, r) for (a, b), (c, d) in zip(P.tolist(), Q.tolist())),
            dtype=bool,
            count=len(P),
        )

    def clearance(self, p: ArrayLike, border: bool = True) -> float:
        """
        Distance (metres) from the world point ``p`` to the nearest obstacle.

        0 if ``p`` is inside an obstacle or outside the bounds. ``border``
        counts the outside of the bounds as an obstacle. Grid worlds are
        accurate to ``GRID_EPS`` cells (the obstacles' shrink).
        """
        return self._clearance(float(p[0]), float(p[1]), None, None, border)

    def segment_clearance(self, p: ArrayLike, q: ArrayLike, border: bool = True) -> float:
        """Distance (metres) from the segment p-q to the nearest obstacle; 0 if it collides."""
        return self._clearance(float(p[0]), float(p[1]), float(q[0]), float(q[1]), border)

    def convex_free(self, points: ArrayLike, grow: float = 0.0) -> bool:
        """
        True iff the convex hull of the world points (an (n, 2) array, metres) is free.

        Exact (a ``fcl.Convex`` prism against the BVH, plus the inside test of
        one hull point). Degenerate hulls (a point or a segment) are allowed.
        ``grow`` (metres, >= 0) first pushes the hull out conservatively (see
        :func:`grown_hull`).
        """
        hull = grown_hull(self._points_to_units(points), float(grow) / self._scale)
        return self._hull_free(hull)

    def polygon_free(self, polygon: ArrayLike) -> bool:
        """
        True iff the simple polygon (an (n, 2) array of its vertices in order,
        metres; any orientation, not necessarily convex) is free.
        """
        u = self._points_to_units(polygon)
        x, y = float(u[0, 0]), float(u[0, 1])
        if not self._in_bounds(x, y) or self._inside(x, y):
            return False
        return all(self._hull_free(piece, check_inside=False) for piece in convex_pieces(u))

    def pieces_free(self, pieces: list) -> bool:
        """
        True iff the union of convex polygons (each a CCW (k, 2) array, metres,
        e.g. from :func:`convex_pieces`), assumed connected, is free.
        """
        units = [self._points_to_units(piece) for piece in pieces]
        x, y = float(units[0][0, 0]), float(units[0][0, 1])
        if not self._in_bounds(x, y) or self._inside(x, y):
            return False
        return all(self._hull_free(u, check_inside=False) for u in units)

    def polygon_clearance(self, polygon: ArrayLike, border: bool = True) -> float:
        """Distance (metres) from the simple polygon to the nearest obstacle; 0 if it collides."""
        u = self._points_to_units(polygon)
        if not self.polygon_free(polygon):
            return 0.0
        target = self._world if border else self._obstacles_only()
        if target is None:
            return math.inf
        # the polygon is free, so its distance is its boundary's
        # (FCL's GJK distances for convex prisms are inaccurate)
        n = len(u)
        d = min(
            self._distance_units(*u[k].tolist(), *u[(k + 1) % n].tolist(), target) for k in range(n)
        )
        return max(0.0, d - self._eps) * self._scale

    # -- internals (internal units) ------------------------------------------------------------

    def _to_units(self, x: float, y: float) -> tuple[float, float]:
        return (x - self._ox) / self._scale, (y - self._oy) / self._scale

    def _in_bounds(self, x: float, y: float) -> bool:
        return self._bx0 <= x <= self._bx1 and self._by0 <= y <= self._by1

    def _point_free(self, px: float, py: float, r: float) -> bool:
        x, y = (px - self._ox) / self._scale, (py - self._oy) / self._scale
        if not (self._bx0 <= x <= self._bx1 and self._by0 <= y <= self._by1):
            return False
        if self._inside(x, y):
            return False
        if r == 0.0:
            return True
        pr = self._probes
        pr.sphere.radius = r
        centre = pr.centre
        centre[0], centre[1] = x, y
        pr.sphere_obj.setTranslation(centre)
        req, res = fcl.CollisionRequest(), fcl.CollisionResult()
        return fcl.collide(pr.sphere_obj, self._world, req, res) == 0

    def _segment_free(self, px: float, py: float, qx: float, qy: float, r: float) -> bool:
        s = self._scale
        x0, y0 = (px - self._ox) / s, (py - self._oy) / s
        x1, y1 = (qx - self._ox) / s, (qy - self._oy) / s
        bx0, bx1, by0, by1 = self._bx0, self._bx1, self._by0, self._by1
        if not (bx0 <= x0 <= bx1 and by0 <= y0 <= by1 and bx0 <= x1 <= bx1 and by0 <= y1 <= by1):
            return False
        if self._inside(x0, y0):
            return False
        dx, dy = x1 - x0, y1 - y0
        length = math.hypot(dx, dy)
        pr = self._probes
        centre = pr.centre
        centre[0], centre[1] = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        if length == 0.0:
            if r == 0.0:
                return True
            pr.sphere.radius = r
            obj = pr.sphere_obj
            obj.setTranslation(centre)
        elif r == 0.0:
            # zero-thickness vertical rectangle along the segment: its footprint is the segment
            side = pr.side
            side[0] = length
            pr.box.side = side
            th = 0.5 * math.atan2(dy, dx)
            obj = pr.box_obj
            obj.setTranslation(centre)
            obj.setQuatRotation((math.cos(th), 0.0, 0.0, math.sin(th)))
        else:
            # capsule axis (local z) turned onto the segment: 90 degrees about z x d
            pr.capsule.radius = r
            pr.capsule.lz = length
            c = math.sqrt(0.5) / length
            obj = pr.capsule_obj
            obj.setTranslation(centre)
            obj.setQuatRotation((math.sqrt(0.5), -dy * c, dx * c, 0.0))
        # a fresh request and result per query: python-fcl results OR-accumulate
        return fcl.collide(obj, self._world, fcl.CollisionRequest(), fcl.CollisionResult()) == 0

    def _points_to_units(self, points: ArrayLike) -> NDArray[np.float64]:
        pts = np.asarray(points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0:
            raise InputError(f"polygon/points must be (n, 2) with n >= 1, got shape {pts.shape}")
        return (pts - self._offset) / self._scale

    def _prism_object(self, hull: NDArray[np.float64]) -> fcl.CollisionObject:
        """A CollisionObject: the prism over a CCW convex polygon (internal units), mid-height."""
        n = len(hull)
        h = 0.25 * (self._z1 - self._z0)
        if n < 3:  # a point or a segment: a zero-radius sphere / capsule
            a, b = hull[0], hull[-1]
            dx, dy = float(b[0] - a[0]), float(b[1] - a[1])
            length = math.hypot(dx, dy)
            centre = np.array([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), self._zmid])
            if length == 0.0:
                return fcl.CollisionObject(fcl.Sphere(0.0), fcl.Transform(centre))
            c = math.sqrt(0.5) / length
            q = np.array([math.sqrt(0.5), -dy * c, dx * c, 0.0])
            tf = fcl.Transform(q / np.linalg.norm(q), centre)
            return fcl.CollisionObject(fcl.Capsule(0.0, length), tf)
        verts = np.empty((2 * n, 3))
        verts[:n, :2], verts[:n, 2] = hull, self._zmid - h
        verts[n:, :2], verts[n:, 2] = hull, self._zmid + h
        i = np.arange(n)
        j = (i + 1) % n
        sides = np.column_stack([np.full(n, 4), i, j, n + j, n + i]).ravel()
        faces = np.concatenate([[n], i[::-1], [n], n + i, sides]).astype(np.int32)
        return fcl.CollisionObject(fcl.Convex(verts, n + 2, faces), fcl.Transform())

    def _hull_free(self, hull: NDArray[np.float64], check_inside: bool = True) -> bool:
        """The prism over a CCW convex polygon (internal units) is free (and vertex 0 outside)."""
        x, y = float(hull[0, 0]), float(hull[0, 1])
        if check_inside and (not self._in_bounds(x, y) or self._inside(x, y)):
            return False
        obj = self._prism_object(hull)
        return fcl.collide(obj, self._world, fcl.CollisionRequest(), fcl.CollisionResult()) == 0

    def _obstacles_only(self) -> fcl.CollisionObject:
        if self._world_no_border is None:
            v, f = self._obstacle_geometry()
            self._world_no_border = _bvh(v, f) if len(f) else None
        return self._world_no_border

    def _clearance(self, px, py, qx, qy, border: bool) -> float:
        x0, y0 = self._to_units(px, py)
        seg = qx is not None
        x1, y1 = self._to_units(qx, qy) if seg else (x0, y0)
        if not (self._in_bounds(x0, y0) and self._in_bounds(x1, y1)) or self._inside(x0, y0):
            return 0.0
        target = self._world if border else self._obstacles_only()
        if target is None:
            return math.inf
        if seg and not self._segment_free(px, py, qx, qy, 0.0):
            return 0.0
        return max(0.0, self._distance_units(x0, y0, x1, y1, target) - self._eps) * self._scale

    def _distance_units(self, x0: float, y0: float, x1: float, y1: float, target) -> float:
        """
        FCL distance (internal units) from a free point or segment to ``target``.

        A point is a ``fcl.Sphere(0)`` (FCL's sphere-triangle distance is exact).
        A segment is a thin capsule of radius ``rho`` plus ``rho``: libccd's GJK
        distance is unreliable for a zero-radius capsule (errors up to 0.1 cell
        measured), accurate to ~1e-6 for ``rho = 1e-3``.
        """
        dx, dy = x1 - x0, y1 - y0
        length = math.hypot(dx, dy)
        centre = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1), self._zmid])
        if length == 0.0:
            obj = fcl.CollisionObject(fcl.Sphere(0.0), fcl.Transform(centre))
            return float(fcl.distance(obj, target, fcl.DistanceRequest(), fcl.DistanceResult()))
        c = math.sqrt(0.5) / length
        q = np.array([math.sqrt(0.5), -dy * c, dx * c, 0.0])
        tf = fcl.Transform(q / np.linalg.norm(q), centre)
        for rho in (1e-3, 1e-6):
            obj = fcl.CollisionObject(fcl.Capsule(rho, length), tf)
            d = float(fcl.distance(obj, target, fcl.DistanceRequest(), fcl.DistanceResult()))
            if d > 0.0:
                return d + rho
        return 0.0


# -- the segment-checker protocol ----------------------------------------------------------


class FclSegmentChecker:
    """
    The FCL swept-disc segment checker (the project's segment-checker protocol).

    ``checker(p, q)`` is True iff a disc of ``radius`` metres moving straight
    from world point p to q stays free in ``world`` (exact swept volume; see
    :class:`FclWorld`).

    Parameters
    ----------
    world : FclWorld
      The obstacles (built once, e.g. ``FclWorld.from_grid(grid)``).
    radius : float, metres
      Robot radius, >= 0 (applied to the raw obstacles: do not inflate the grid too).

    Attributes
    ----------
    checks : int
      Segment checks done (``__call__`` and each row of ``many``).

    Thread-safe apart from the ``checks`` counter (increments may be lost under contention).
    """

    def __init__(self, world: FclWorld, radius: Number = 0.0):
        if not isinstance(world, FclWorld):
            raise InputError(f"`world` must be an FclWorld, got {type(world).__name__}")
        self.world = world
        self.radius = _check_radius(radius)
        self._r = self.radius / world._scale
        self.checks = 0

    def __repr__(self) -> str:
        return f"<FclSegmentChecker radius {self.radius:g} m on {self.world!r}>"

    def __call__(self, p: ArrayLike, q: ArrayLike) -> bool:
        self.checks += 1
        return self.world._segment_free(float(p[0]), float(p[1]), float(q[0]), float(q[1]), self._r)

    def many(self, P: ArrayLike, Q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, True = free."""
        out = self.world.segments_free(P, Q, self.radius)
        self.checks += len(out)
        return out

    def point_free(self, p: ArrayLike) -> bool:
        """True iff the disc at the world point p is free."""
        return self.world._point_free(float(p[0]), float(p[1]), self._r)

    def clearance(
        self, points: ArrayLike, max_dist: float = math.inf, border: bool = False
    ) -> NDArray[np.float64]:
        """
        Distance (metres) from each segment of a polyline to the nearest
        obstacle (of the disc's centre line: subtract ``radius`` for the disc's
        own clearance), capped at ``max_dist``; one point gives that point's
        clearance. ``border`` also counts the outside of the bounds as obstacle.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0:
            raise InputError(f"`points` must be an (n, 2) array with n >= 1, got shape {pts.shape}")
        w = self.world
        if len(pts) == 1:
            d = [w.clearance(pts[0], border=border)]
        else:
            d = [w.segment_clearance(a, b, border=border) for a, b in zip(pts[:-1], pts[1:])]
        return np.minimum(np.asarray(d, dtype=np.float64), max_dist)

    def min_clearance(self, points: ArrayLike, max_dist: float = math.inf, border: bool = False) -> float:
        """The smallest of :meth:`clearance` (metres)."""
        return float(np.min(self.clearance(points, max_dist=max_dist, border=border)))


def make_segment_checker(
    grid: OccupancyGrid,
    backend: str = "grid",
    radius: Number = 0.0,
    height: Number = 1.0,
):
    """
    A segment checker for ``grid``: the exact grid line of sight or the FCL swept disc.

    Parameters
    ----------
    grid : OccupancyGrid
      The raw (not inflated) map.
    backend : {"grid", "fcl"}
      ``"grid"``: :class:`~ompl_improved_astar.search.GridSegmentChecker` on
      ``grid.inflate(radius)`` (cell-centre inflation); ``"fcl"``:
      :class:`FclSegmentChecker` of a disc of ``radius`` over the grid's
      extruded world (built once per grid and height, cached).
    radius : float, metres
      Robot radius, >= 0.
    height : float, metres
      Extrusion height for the FCL world.

    Raises
    ------
    InputError
      Unknown backend (the message lists the valid ones), bad radius or height.
    """
    from .search import GridSegmentChecker

    if backend not in BACKENDS:
        raise InputError(f"`backend` must be one of {', '.join(BACKENDS)}, got {backend!r}")
    r = _check_radius(radius)
    if backend == "grid":
        return GridSegmentChecker(grid.inflate(r) if r > 0.0 else grid)
    return FclSegmentChecker(FclWorld.from_grid(grid, height), r)
