"""
fcl/world.py
------------

:class:`FclWorld`: the obstacles of a planar robot as vertical prisms in one
``fcl.BVHModel`` built once and reused for every query:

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
:meth:`FclWorld.point_free_xy` and :meth:`FclWorld.segment_free_xy` are the
same queries on plain floats without input checks, for adapters that call them
per state (OMPL validity checkers, motion validators).
:meth:`FclWorld.segments_free_xy`, :meth:`FclWorld.points_free_xy` and
:meth:`FclWorld.polyline_free_xy` answer many of them at once with the same
verdicts: a conservative broad phase (for grid worlds the exact distance of each
segment to the grid's obstacle squares, :func:`_core.polyline_clearance`; else
:class:`~.broad.BroadPhase` over the BVH's triangles) clears the motions that
stay farther than a margin (``BROAD_MARGIN``) from every wall, and FCL is asked
only about the others.

Semantics (the same as the grid line of sight of :mod:`..search`):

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

Thread safety: a world's geometry is immutable after construction (the broad
phase is built once, under a lock, and only read afterwards); the FCL
probe objects each query mutates are per thread (``threading.local``), so
one world can be queried from several threads.
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
from collections.abc import Callable

import fcl  # python-fcl (absolute import: not this package)
import numpy as np
import trimesh

from .. import _core
from .._checks import non_negative, positive
from .._grid_cache import derived
from ..errors import InputError
from ..grid import OccupancyGrid
from ..typed import ArrayLike, NDArray, Number, PointLike
from .broad import BROAD_MARGIN, BroadPhase
from .geometry import (
    GRID_EPS,
    EvenOdd,
    convex_pieces,
    frame_rectangles,
    grid_outline,
    grid_rectangles,
    grown_hull,
)
from .meshes import check_bounds, extrude_edges, extrude_rectangles, load_mesh, section_edges

log = logging.getLogger(__name__)

__all__ = ["FclWorld", "BOUNDS_TOL", "check_radius"]

#: Points within this many internal units (cells for grids) outside the bounds count as on them.
BOUNDS_TOL = 1e-9


def check_radius(radius: Number, what: str = "radius") -> float:
    """A robot radius (metres) as a finite float >= 0; InputError naming ``what`` otherwise."""
    return non_negative(radius, what)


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
        inside: Callable[[float, float], bool],
        *,
        inside_many: Callable[[NDArray[np.float64]], NDArray[np.bool_]] | None = None,
        scale: float = 1.0,
        offset: ArrayLike = (0.0, 0.0),
        z_units: tuple[float, float] = (0.0, 1.0),
        height: float = 1.0,
        name: str | None = None,
        rectangles: NDArray[np.float64] | None = None,
        obstacle_geometry: Callable[[], tuple[NDArray[np.float64], NDArray[np.int64]]] | None = None,
        eps_units: float = 0.0,
        build_time_s: float = 0.0,
    ) -> None:
        self._scale = float(scale)
        self._offset = np.asarray(offset, dtype=np.float64)
        self._ox, self._oy = float(self._offset[0]), float(self._offset[1])
        self._lo = np.asarray(bounds_units[0], dtype=np.float64)
        self._hi = np.asarray(bounds_units[1], dtype=np.float64)
        # closed bounds with the grid's snap tolerance (within BOUNDS_TOL units counts as on them)
        self._bx0, self._by0 = float(self._lo[0]) - BOUNDS_TOL, float(self._lo[1]) - BOUNDS_TOL
        self._bx1, self._by1 = float(self._hi[0]) + BOUNDS_TOL, float(self._hi[1]) + BOUNDS_TOL
        self._inside = inside
        self._inside_many = inside_many  # `inside` of the rows of an (m, 2) array (the same verdicts), or None
        self._broad: BroadPhase | None = None  # built on the first batch query (immutable)
        #: grid worlds: the occupancy (uint8) the walls were built from (the batch broad phase)
        self._grid_u8: NDArray[np.uint8] | None = None
        self._broad_lock = threading.Lock()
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
        self._rect_source: NDArray[np.bool_] | None = None  # grid worlds: the occupancy array, for the lazy `rectangles`
        self._plane_z: float | None = None  # mesh worlds: the height (metres) the mesh was cut at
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
        height = positive(height, "height")
        if not cache:
            return cls._build_grid(grid, height, walls)
        return derived(grid, ("fcl_world", height, bool(walls)), lambda: cls._build_grid(grid, height, walls))

    @classmethod
    def _build_grid(cls, grid: OccupancyGrid, height: float, walls: bool = True) -> FclWorld:
        t0 = time.perf_counter()
        occ = grid.occupied
        zt = height / grid.resolution
        if walls:
            verts, faces = extrude_edges(grid_outline(occ, GRID_EPS, border=True), 0.0, zt)
        else:
            verts, faces = extrude_rectangles(grid_rectangles(occ, GRID_EPS, border=True), 0.0, zt)
        u8 = grid.occupied_u8

        def inside(x: float, y: float) -> bool:
            return not _core.point_free(u8, x, y)

        def inside_many(xy: NDArray[np.float64]) -> NDArray[np.bool_]:
            # a zero-length segment_free is point_free: it asks blocked_at(x, y) and, for a free
            # point, walks no grid line and asks the same point again (line_of_sight.cpp)
            return ~_core.segments_free(u8, np.hstack([xy, xy]))

        def obstacles_only() -> tuple[NDArray[np.float64], NDArray[np.int64]]:
            if walls:
                return extrude_edges(grid_outline(occ, GRID_EPS, border=False), 0.0, zt)
            return extrude_rectangles(grid_rectangles(occ, GRID_EPS, border=False), 0.0, zt)

        bounds = np.array([[0.0, 0.0], [float(grid.cols), float(grid.rows)]])
        world = cls(
            verts, faces, bounds, inside, inside_many=inside_many,
            scale=grid.resolution, offset=grid.origin, z_units=(0.0, zt), height=height,
            name=grid.name, obstacle_geometry=obstacles_only, eps_units=GRID_EPS,
        )
        world._rect_source = occ
        world._grid_u8 = u8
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
        mesh = load_mesh(path)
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
        edges, xy = section_edges(mesh, z, name=label)
        z = float(z)
        height = positive(height, "height")
        lo, hi = (xy[0], xy[1]) if bounds is None else check_bounds(bounds)
        # internal units: metres relative to the lower-left bound, walls around the plane
        off = lo
        e = edges - off
        hi_u = hi - off
        extent = float(max(hi_u))
        zt = height
        frame = frame_rectangles(np.zeros(2), hi_u, max(extent * 0.01, 1e-3))
        wv, wf = extrude_edges(e, 0.0, zt)
        fv, ff = extrude_rectangles(frame, 0.0, zt)
        verts = np.vstack([wv, fv])
        faces = np.vstack([wf, ff + len(wv)])
        even_odd = EvenOdd(e)
        world = cls(
            verts, faces, np.array([np.zeros(2), hi_u]), even_odd,
            scale=1.0, offset=off, z_units=(0.0, zt), height=height, name=label,
            obstacle_geometry=lambda: extrude_edges(e, 0.0, zt),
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
    def scale(self) -> float:
        """Metres per internal unit (a grid world's resolution; 1 for mesh worlds)."""
        return self._scale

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
            v, f = extrude_rectangles(self.rectangles, 0.0, self.height)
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

    def contains(self, p: PointLike) -> bool:
        """True iff the world point lies in the world's closed bounds."""
        x = (float(p[0]) - self._ox) / self._scale
        y = (float(p[1]) - self._oy) / self._scale
        return self._bx0 <= x <= self._bx1 and self._by0 <= y <= self._by1

    def inside_obstacle(self, p: PointLike) -> bool:
        """True iff the world point lies inside an obstacle or outside the bounds."""
        x = (float(p[0]) - self._ox) / self._scale
        y = (float(p[1]) - self._oy) / self._scale
        if not (self._bx0 <= x <= self._bx1 and self._by0 <= y <= self._by1):
            return True
        return self._inside(x, y)

    def point_free(self, p: PointLike, radius: Number = 0.0) -> bool:
        """
        True iff a disc of ``radius`` metres centred at the world point ``p`` is free.

        Raises
        ------
        InputError
          ``radius`` < 0 or not finite.
        """
        return self._point_free(float(p[0]), float(p[1]), check_radius(radius) / self._scale)

    def segment_free(self, p: PointLike, q: PointLike, radius: Number = 0.0) -> bool:
        """
        True iff a disc of ``radius`` metres moving straight from ``p`` to ``q`` stays free.

        Exact: the swept volume (a capsule along the segment, a zero-thickness
        box for radius 0) is tested against the obstacle BVH, and the start
        against the obstacles' inside.
        """
        return self._segment_free(
            float(p[0]), float(p[1]), float(q[0]), float(q[1]), check_radius(radius) / self._scale
        )

    def point_free_xy(self, x: float, y: float, radius: float = 0.0) -> bool:
        """
        :meth:`point_free` on plain floats (world metres), without input checks.

        For adapters called once per state (OMPL validity checkers): ``radius``
        must already be a finite float >= 0 (see :func:`check_radius`).
        """
        return self._point_free(x, y, radius / self._scale)

    def segment_free_xy(self, px: float, py: float, qx: float, qy: float, radius: float = 0.0) -> bool:
        """
        :meth:`segment_free` on plain floats (world metres), without input checks.

        For adapters called once per motion (segment checkers, OMPL motion
        validators): ``radius`` must already be a finite float >= 0.
        """
        return self._segment_free(px, py, qx, qy, radius / self._scale)

    def segments_free(self, P: ArrayLike, Q: ArrayLike, radius: Number = 0.0) -> NDArray[np.bool_]:
        """
        (m, 2), (m, 2) metres -> (m,) bool, True = the disc's straight motion is free:
        :meth:`segment_free` of each row, batched (see :meth:`segments_free_xy`).
        """
        P = np.atleast_2d(np.asarray(P, dtype=np.float64))
        Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
        if P.shape != Q.shape or P.ndim != 2 or P.shape[1] != 2:
            raise InputError(f"`P` and `Q` must both be (m, 2) arrays, got {P.shape} and {Q.shape}")
        return self.segments_free_xy(P, Q, check_radius(radius))

    def segments_free_xy(
        self, P: NDArray[np.float64], Q: NDArray[np.float64], radius: float = 0.0
    ) -> NDArray[np.bool_]:
        """
        :meth:`segment_free_xy` of every row of (m, 2) float64 arrays (metres), without
        input checks: the same verdicts, motion by motion, with few FCL queries.

        The bounds and inside tests run vectorised on the same floats; a conservative
        planar broad phase (:class:`~.broad.BroadPhase`) then clears every motion whose
        swept area stays farther than ``BROAD_MARGIN`` from every triangle of the BVH,
        and only the others are asked to FCL, one :meth:`segment_free_xy` each.
        """
        return self._batch(P, Q, radius / self._scale, segments=True)

    def polyline_free_xy(
        self, points: NDArray[np.float64], radius: float = 0.0
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """
        (n, 2) float64 metres -> (:meth:`points_free_xy` of the points,
        :meth:`segments_free_xy` of the motions between consecutive points): the same
        verdicts, with the shared work (units, bounds, inside tests, the broad phase of
        a grid world: a state is apart from the walls when a motion it ends is) done once.
        """
        U = (points - self._offset) / self._scale
        n = len(U)
        x, y = U[:, 0], U[:, 1]
        if (
            n < 2
            or self._grid_u8 is None
            or not bool(np.all((self._bx0 <= x) & (x <= self._bx1) & (self._by0 <= y) & (y <= self._by1)))
        ):
            return self.points_free_xy(points, radius), self.segments_free_xy(points[:-1], points[1:], radius)
        r = radius / self._scale
        states = ~self._inside_all(U)
        motions = states[:-1].copy()
        lim = r + BROAD_MARGIN * (1.0 + r) + self._eps  # as in _batch
        d = np.asarray(_core.polyline_clearance(self._grid_u8, U, max(2.0 * lim, 1e-2), True))
        clear = d > lim
        near = np.flatnonzero(motions & ~clear)
        if len(near):
            f = self._segment_free
            pl = points.tolist()
            motions[near] = [f(pl[i][0], pl[i][1], pl[i + 1][0], pl[i + 1][1], r) for i in near.tolist()]
        if r > 0.0:
            apart = np.zeros(n, dtype=bool)
            apart[:-1] = clear
            apart[1:] |= clear
            near = np.flatnonzero(states & ~apart)
            if len(near):
                g = self._point_free
                states[near] = [g(float(points[i, 0]), float(points[i, 1]), r) for i in near.tolist()]
        return states, motions

    def points_free_xy(self, P: NDArray[np.float64], radius: float = 0.0) -> NDArray[np.bool_]:
        """:meth:`point_free_xy` of every row of an (m, 2) float64 array (metres), batched like
        :meth:`segments_free_xy` (for a point robot, no FCL query at all)."""
        return self._batch(P, P, radius / self._scale, segments=False)

    def clearance(self, p: PointLike, border: bool = True) -> float:
        """
        Distance (metres) from the world point ``p`` to the nearest obstacle.

        0 if ``p`` is inside an obstacle or outside the bounds. ``border``
        counts the outside of the bounds as an obstacle. Grid worlds are
        accurate to ``GRID_EPS`` cells (the obstacles' shrink).
        """
        return self._clearance(float(p[0]), float(p[1]), None, None, border)

    def segment_clearance(self, p: PointLike, q: PointLike, border: bool = True) -> float:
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
        d = min(
            self._distance_units(x0, y0, x1, y1, target)
            for (x0, y0), (x1, y1) in zip(u.tolist(), np.roll(u, -1, axis=0).tolist())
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

    def _broad_phase(self) -> BroadPhase:
        bp = self._broad
        if bp is None:
            with self._broad_lock:  # built once; read-only afterwards
                bp = self._broad
                if bp is None:
                    bp = self._broad = BroadPhase(self._vertices, self._faces)
        return bp

    def _inside_all(self, xy: NDArray[np.float64]) -> NDArray[np.bool_]:
        """``inside`` of the rows of an (m, 2) array (internal units)."""
        if self._inside_many is not None:
            return np.asarray(self._inside_many(xy), dtype=bool)
        f = self._inside
        return np.fromiter((f(x, y) for x, y in xy.tolist()), dtype=bool, count=len(xy))

    def _batch(self, P: NDArray[np.float64], Q: NDArray[np.float64], r: float, segments: bool) -> NDArray[np.bool_]:
        """_segment_free / _point_free (r in units) of each row, vectorised (the same floats)."""
        s = self._scale
        U = (P - self._offset) / s  # elementwise: the scalar path's (px - ox) / s
        x0, y0 = U[:, 0], U[:, 1]
        ok = (self._bx0 <= x0) & (x0 <= self._bx1) & (self._by0 <= y0) & (y0 <= self._by1)
        if segments:
            V = (Q - self._offset) / s
            x1, y1 = V[:, 0], V[:, 1]
            ok &= (self._bx0 <= x1) & (x1 <= self._bx1) & (self._by0 <= y1) & (y1 <= self._by1)
        else:
            V = U
        if len(U) == 0:
            return ok
        if ok.all():  # (the usual case: no fancy indexing)
            ok = ~self._inside_all(U)
        else:
            idx = np.flatnonzero(ok)
            if len(idx):
                ok[idx] = ~self._inside_all(U[idx])
        if r == 0.0 and not segments:
            return ok
        every = bool(ok.all())
        idx = np.arange(len(U)) if every else np.flatnonzero(ok)
        if len(idx) == 0:
            return ok
        Ui, Vi = (U, V) if every else (U[idx], V[idx])
        rho = r + BROAD_MARGIN * (1.0 + r)
        if self._grid_u8 is not None:
            # the walls lie in the closed obstacle squares and the outside of the grid, give or
            # take the GRID_EPS of the pinch corners: the swept area is apart from them when
            # the segment's exact distance to the squares (border counted) exceeds rho + eps
            lim = rho + self._eps
            cap = max(2.0 * lim, 1e-2)
            if segments and len(Ui) > 1 and np.array_equal(Ui[1:], Vi[:-1]):  # a polyline
                d = _core.polyline_clearance(self._grid_u8, np.vstack([Ui[:1], Vi]), cap, True)
            else:  # each motion, and (wasted) the gaps between them
                pq = np.empty((2 * len(Ui), 2))
                pq[0::2], pq[1::2] = Ui, Vi
                d = _core.polyline_clearance(self._grid_u8, pq, cap, True)[0::2]
            near = idx[np.asarray(d) <= lim]
        else:
            near = idx[self._broad_phase().candidates(Ui, Vi, rho)]
        if len(near):
            a, b = P[near].tolist(), Q[near].tolist()
            if segments:
                f = self._segment_free
                ok[near] = [f(px, py, qx, qy, r) for (px, py), (qx, qy) in zip(a, b)]
            else:
                g = self._point_free
                ok[near] = [g(px, py, r) for px, py in a]
        return ok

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

    def _obstacles_only(self) -> fcl.CollisionObject | None:
        if self._world_no_border is None:
            if self._obstacle_geometry is None:
                raise InputError("this FclWorld has no obstacle geometry without its border: use border=True")
            v, f = self._obstacle_geometry()
            self._world_no_border = _bvh(v, f) if len(f) else None
        return self._world_no_border

    def _clearance(self, px: float, py: float, qx: float | None, qy: float | None, border: bool) -> float:
        x0, y0 = self._to_units(px, py)
        x1, y1 = self._to_units(qx, qy) if qx is not None and qy is not None else (x0, y0)
        if not (self._in_bounds(x0, y0) and self._in_bounds(x1, y1)) or self._inside(x0, y0):
            return 0.0
        target = self._world if border else self._obstacles_only()
        if target is None:
            return math.inf
        if qx is not None and qy is not None and not self._segment_free(px, py, qx, qy, 0.0):
            return 0.0
        return max(0.0, self._distance_units(x0, y0, x1, y1, target) - self._eps) * self._scale

    def _distance_units(self, x0: float, y0: float, x1: float, y1: float, target: fcl.CollisionObject) -> float:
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

