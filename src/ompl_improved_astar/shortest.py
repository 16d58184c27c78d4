"""
shortest.py
-----------

The exact Euclidean shortest path of a point robot on an occupancy grid: the
measuring stick for "near the true shortest", and fast enough to plan with.
NumPy layer over the compiled core.

The free space is the one of :class:`~ompl_improved_astar.search.GridSegmentChecker`:
everything except the interior of the union of the obstacle squares (cells
outside the grid count as obstacles) and the corner points shared by two
diagonally touching obstacle cells ("pinch corners"). Touching an obstacle
from outside is free. A shortest path in this space is a polyline whose
interior vertices are *convex corners* of the obstacle union: lattice points
with exactly one blocked cell among their four (pinch corners have two,
diagonally, and are blocked themselves; straight wall points have two side by
side, concave corners three: a taut path never bends at either; on the map
border at least two of the four cells are outside, so border points are never
corners).

Two methods (``method=``), both exact:

``"mesh"`` (default): an interval search over a navigation mesh of the free
space, after Polyanya (D. Cui, D. Harabor, A. Grastien, "Compromise-free
Pathfinding on a Navigation Mesh", IJCAI 2017), compiled (``src/cpp/polyanya.h``).
The mesh covers the free cells with axis-aligned rectangles (the maximal
horizontal runs of free cells, merged with the runs above that span exactly
the same columns) whose sides are split wherever the neighbour across changes, so
neighbouring polygons share exact edges; polygons that touch only at a point
(a pinch corner) are not neighbours, and the search crosses edges of positive
length only. A search node is an interval of an edge with a root (the start or
a corner) that sees all of it; it is expanded by projecting the cone root ->
interval through the polygon beyond (every rectangle has neighbours above and
below only, so the cone's part on the far side is the x-range between its two
rays there, and a range strictly inside the far side's one portal passes on
without scanning the side); a convex corner inside the cone becomes a
turn, which roots new intervals in the taut sector around it (between the
straight continuation and the blocked cell); f = g(root) + the exact lower
bound through the interval (the goal reflected across the edge); a turn is
pruned when its corner was reached as short before, ties included (of two
equally short arrivals, only points in both taut sectors can have their
shortest path through the corner: see ``polyanya.h``); a corner beside a
staircase wall is no turn at all unless the start or the goal lies next to it
(when the mesh is built, a line through the corner is found whose wall side is
closed off by blocked cells within a small box holding no other convex corner:
a shortest path bending there would have to end in that box); an interval with a
single successor is expanded at once (no open-list traffic along chains of
thin polygons), and so are a turn's successors, unless the f exceeds the open
list's best by more than 2 cells. Landmarks (ALT, Goldberg and Harrelson 2005) sharpen the straight-line
bound where paths detour: at construction, one-to-all searches from 4
far-apart points give every mesh vertex its exact distance to each; a query
brackets the goal's distances from the vertices of its (convex) polygon, and
the triangle inequality then bounds every corner's distance to the goal from
below, which raises the f of its turn and of every interval rooted at it
(admissible: the optimum stays exact). The polygons' biconnected components and their block-cut
tree are computed with the mesh: an optimal path never enters a polygon off
the tree path between the start's and the goal's components (it would leave
and re-enter the same convex cut polygon), so on a maze (a tree of corridors)
the search sees only the corridor between start and goal. The mesh is built
once per grid (:func:`navmesh`, cached: the first query runs on the plain mesh, the second
builds the landmarks, which make most of the cost) and shared read-only; the search
releases the GIL and keeps its workspace per thread, so one grid serves many
threads. Free-space components are labelled with the mesh, so an unreachable
goal costs two point look-ups. Time: like A* over the mesh's intervals (a
polygon is expanded once per root whose cone crosses it within the f bound),
memory O(vertices) per thread plus O(nodes) per query.

Measured on this project's 2-core machine (``python
benchmarks/exact_shortest.py --cpu``: per map 20 scenario problems spread over
the lengths plus the 10 longest, minimum of 3 runs, thread CPU time, our JPS
search in the same run; the machine was shared, load average ~3-4, so the
absolute times are inflated and the ratio is the figure to read), median /
slowest query, and the median of mesh time / JPS time:

=================  ========  ========  =================  =====
map                polygons  build     mesh (med / max)   / JPS
=================  ========  ========  =================  =====
maze512-1-0           41671  136 ms    0.30 / 0.46 ms      0.22
64room_005              248  1.6 ms    0.017 / 0.03 ms     0.45
Paris_1_1024           7959  50 ms     0.20 / 0.65 ms      1.3
Paris_1_256            2009  8.8 ms    0.058 / 0.31 ms     1.3
random-64-64-20         674  7.0 ms    0.018 / 0.07 ms     0.68
arena                    40  0.10 ms   0.004 / 0.01 ms     0.30
=================  ========  ========  =================  =====

(the visibility method: 8-120 s on maze512-1-0, up to 6 s on Paris_1_1024).
The city maps are the hard case: their staircase streets cut the free space
into many thin rectangles (6604 of Paris_1_1024's 7959 are one row high),
which every cone crosses one by one (JPS jumps along open streets in a few
expansions); the strip step makes each crossing a few comparisons (none of
the side's vertices scanned when the cone passes inside its one portal), and the
landmarks cut the long detours there but not the typical query's 15-25 %
local detours.

``"visibility"``: A* with the Euclidean heuristic over the visibility graph of
the corners plus start and goal, in NumPy, kept as the independent reference.
The graph is implicit and its edges are checked lazily, when their tail vertex
is expanded, in one ``checker.many`` batch per expansion, and only the edges
that could still matter:

* *tangent* at both ends: at a corner whose blocked cell lies in the quadrant
  (sx, sy), an edge pointing strictly into that quadrant or the opposite one
  cannot be on a shortest path (the classic reduced visibility graph);
* *taut* at the tail: the turn parent -> u -> v must wrap around u's blocked
  cell, otherwise the corner could be cut;
* the edge must improve the tentative distance of its head, and keep
  ``g + |uv| + |v goal|`` within an upper bound (the length of the
  8-connected grid A* path, which is free by construction, so no shortest
  path is pruned).

The grid A* run doubles as the connectivity test, so an unreachable goal
costs one compiled A* and no visibility checks. With K corners and E expanded
vertices (E <= K + 1), time is O(E K) NumPy work plus at most O(E K) segment
checks of O(segment length in cells) each, memory O(K + grid): about 1 ms on
40x40 maps, 5 ms on random-64-64-20, 50 ms on Paris_1_256 (slowest seen
0.45 s), 0.2-6 s per query on Paris_1_1024 and 8-120 s on maze512-1-0 (~10^8
segment checks per long query).

Both answers are exact up to floating point: lattice corners are exact
integers in cell units, both treat points within 1e-9 cells of a grid line as
on it. It is the shortest path of a point robot: inflate the grid first for a
disc robot (then it is the shortest path among the inflated grid's cells, not
among the exact Minkowski sum of the obstacles).

>>> import numpy as np
>>> from ompl_improved_astar import OccupancyGrid
>>> from ompl_improved_astar.shortest import shortest_path
>>> occ = np.zeros((10, 10), bool); occ[3:7, 3:7] = True   # one 4x4 block
>>> r = shortest_path(OccupancyGrid(occ), (1.5, 5.0), (8.5, 5.0))
>>> r.found, round(r.length, 9)          # 2 * hypot(1.5, 2) + 4
(True, 9.0)
>>> shortest_path(OccupancyGrid(occ), (1.5, 5.0), (8.5, 5.0), method="visibility").length == r.length
True
"""

from __future__ import annotations

import heapq
import logging
import math
import threading
import time
from dataclasses import dataclass

import numpy as np

from . import _core, defaults
from ._grid_cache import derived
from .checkers import GridSegmentChecker
from .errors import QueryError
from .grid import OccupancyGrid
from .search import astar
from .typed import ArrayLike, BatchSegmentChecker, NDArray, SegmentChecker, ShortestMethod

__all__ = ["ShortestResult", "shortest_path", "convex_corners", "navmesh"]

log = logging.getLogger(__name__)

#: slack (cell units) of the distance comparisons; lattice corners are exact integers
_TOL = 1e-9
_MESH = ShortestMethod.MESH.value


@dataclass
class ShortestResult:
    """
    The exact shortest path between two points of an occupancy grid.

    Attributes
    ----------
    found : bool
      False when the goal cannot be reached (not an error).
    path : (n, 2) float, metres
      Start point, the obstacle corners the path bends at, goal point; empty
      if not found.
    length : float, metres
      Euclidean length of ``path``; ``inf`` if not found.
    vertices : int
      ``visibility``: vertices of the visibility graph (convex corners +
      start + goal). ``mesh``: polygons of the navigation mesh.
    edges : int
      ``visibility``: edges found free and relaxed by the search (a lazily
      explored part of the visibility graph). ``mesh``: search nodes generated
      (intervals, turns and goal candidates pushed onto the open list).
    time_s : float
      Wall time, seconds (``visibility``: the grid A* bound included;
      ``mesh``: the mesh build of the first query on a grid included).
    checks : int
      Segment checks done (``visibility``: visibility checks, the straight
      line and the check of the A* bound path; ``mesh``: the check of the
      result's segments with ``checker``).
    expansions : int
      ``visibility``: vertices expanded by the A* over the visibility graph.
      ``mesh``: search nodes expanded (intervals and turns).
    turns : int
      ``mesh``: corners that became roots of the search (turn nodes
      expanded); 0 for ``visibility``.
    method : str
      The method that produced the answer (``typed.ShortestMethod``).
    """

    found: bool
    path: NDArray[np.float64]
    length: float
    vertices: int
    edges: int
    time_s: float
    checks: int = 0
    expansions: int = 0
    turns: int = 0
    method: str = "visibility"


def convex_corners(occupied: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """
    The convex corners of the obstacle union of a grid (outside = obstacle).

    Parameters
    ----------
    occupied : (rows, cols) bool
      ``OccupancyGrid.occupied`` (indexed [row, col], row up).

    Returns
    -------
    corners : (k, 2) int, cell units
      Lattice points (x, y) = (col, row) with exactly one blocked cell among
      the four around them.
    quadrant : (k, 2) int
      (sx, sy) in {-1, 1}^2: the blocked cell is ``corner + [0, sx] x [0, sy]``.
    """
    occ = np.asarray(occupied, dtype=bool)
    rows, cols = occ.shape
    pad = np.ones((rows + 2, cols + 2), dtype=bool)
    pad[1:-1, 1:-1] = occ
    # lattice point (x, y) = (c, r) is surrounded by cells (c-1, r-1), (c, r-1), (c-1, r), (c, r),
    # i.e. padded [r, c], [r, c+1], [r+1, c], [r+1, c+1]
    quads = ((pad[:-1, :-1], -1, -1), (pad[:-1, 1:], 1, -1), (pad[1:, :-1], -1, 1), (pad[1:, 1:], 1, 1))
    count = np.sum([q for q, _, _ in quads], axis=0, dtype=np.int8)
    one = count == 1
    sx = np.zeros(one.shape, dtype=np.int64)
    sy = np.zeros(one.shape, dtype=np.int64)
    for q, dx, dy in quads:
        m = one & q
        sx[m], sy[m] = dx, dy
    r_idx, c_idx = np.nonzero(one)
    corners = np.stack([c_idx, r_idx], axis=1).astype(np.int64)
    quadrant = np.stack([sx[r_idx, c_idx], sy[r_idx, c_idx]], axis=1)
    return corners, quadrant


def shortest_path(
    grid: OccupancyGrid,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    cells: bool = False,
    checker: SegmentChecker | None = None,
    method: str = defaults.SHORTEST_METHOD,
) -> ShortestResult:
    """
    The exact Euclidean shortest path for a point robot on an occupancy grid.

    Parameters
    ----------
    grid : OccupancyGrid
      The (already inflated) grid.
    start, goal : (2,) float, metres; or (col, row) ints with ``cells=True``
      Query points (``cells=True``: the cell centres, as :func:`~ompl_improved_astar.search.astar`).
    cells : bool
      Read ``start`` and ``goal`` as (col, row) cells.
    checker : segment checker, optional
      Default ``GridSegmentChecker(grid)``; pass one to share its ``checks``
      counter. ``visibility``: used for the visibility checks (its ``many``
      if it has one, else one call per segment); it must implement the
      grid's blocked set, because the candidate corners are derived from the
      grid. ``mesh``: the search reads the grid only; the result's segments
      are then checked with ``checker``, and a checker stricter than the grid
      that rejects one gives ``found=False`` (logged).
    method : {"mesh", "visibility"}
      ``mesh`` (default): the compiled interval search over the grid's
      navigation mesh; ``visibility``: the NumPy visibility-graph A* (the
      slow independent reference). Both are exact.

    Returns
    -------
    ShortestResult

    Raises
    ------
    QueryError
      Start or goal not finite, outside the grid, in an occupied cell, or on
      a blocked point (a pinch corner).
    InputError
      ``method`` is not one of the methods.
    """
    kind = ShortestMethod.MESH if method == "mesh" else ShortestMethod.parse(method, "method")  # fast path
    t0 = time.perf_counter()
    if cells and kind is ShortestMethod.MESH:  # fast path: a free cell's centre is a free point
        cs, cg = _free_cell(grid, start), _free_cell(grid, goal)
        if cs is None:
            c = grid.check_cell(start, "start")
            cs = int(c[0]), int(c[1])
        if cg is None:
            c = grid.check_cell(goal, "goal")
            cg = int(c[0]), int(c[1])
        # the path's end points are then the cell centres as the search returns them, (c + 0.5) * res + origin:
        # the cell_to_world points exactly
        return _mesh_path(grid, None, None, (cs[0] + 0.5, cs[1] + 0.5), (cg[0] + 0.5, cg[1] + 0.5), checker, t0)
    if cells:
        s_pt = grid.cell_to_world(grid.check_cell(start, "start"))
        g_pt = grid.cell_to_world(grid.check_cell(goal, "goal"))
    else:
        s_pt = grid.check_point(start, "start")
        g_pt = grid.check_point(goal, "goal")
    occ = grid.occupied_u8
    ends = grid.world_to_grid_units(np.array([s_pt, g_pt]))
    for pt, u, what in ((s_pt, ends[0], "start"), (g_pt, ends[1], "goal")):
        if not _core.point_free(occ, float(u[0]), float(u[1])):
            raise QueryError(f"{what} ({pt[0]:g}, {pt[1]:g}) lies on a blocked point (a diagonal pinch corner)")
    if kind is ShortestMethod.MESH:
        e = _snap(ends)
        return _mesh_path(grid, s_pt, g_pt, (e[0, 0], e[0, 1]), (e[1, 0], e[1, 1]), checker, t0)
    exact = GridSegmentChecker(grid)
    if checker is None:
        checker = exact
    res = float(grid.resolution)
    n_checks = 1
    corners, quadrant = convex_corners(grid.occupied)
    n_vert = len(corners) + 2

    def done(
        found: bool, path_units: NDArray[np.float64] | None, edges: int = 0, expansions: int = 0
    ) -> ShortestResult:
        if not found or path_units is None:
            return ShortestResult(False, np.zeros((0, 2)), math.inf, n_vert, edges,
                                  time.perf_counter() - t0, n_checks, expansions)
        path = grid.grid_units_to_world(np.asarray(path_units, dtype=np.float64))
        path[0], path[-1] = s_pt, g_pt
        length = float(np.sum(np.hypot(*np.diff(path_units, axis=0).T))) * res
        return ShortestResult(True, path, length, n_vert, edges, time.perf_counter() - t0, n_checks, expansions)

    # snap coordinates within _TOL of a grid line onto it, as the checker does: the tangent and
    # taut tests below are exact, and a start 1e-15 off a wall's face would fail them
    s_u = _snap(grid.world_to_grid_units(s_pt))
    g_u = _snap(grid.world_to_grid_units(g_pt))
    if _free(checker, s_pt[None], g_pt[None])[0]:
        return done(True, np.array([s_u, g_u]))

    # connectivity and an upper bound: the 8-connected grid A* path (free by construction; checked anyway)
    bound = astar(grid, s_pt, g_pt, connectivity=8)
    if not bound.found:
        log.debug("shortest_path: goal unreachable (grid A* found no path)")
        return done(False, None)
    n_checks += len(bound.path) - 1
    if _free(checker, bound.path[:-1], bound.path[1:]).all():
        upper = float(np.sum(np.hypot(*np.diff(bound.path, axis=0).T))) / res
    else:  # pragma: no cover - a checker stricter than the grid's rules
        upper = math.inf

    pts = np.vstack([corners.astype(np.float64), s_u, g_u])  # cell units
    quad = np.vstack([quadrant, [[0, 0], [0, 0]]]).astype(np.float64)
    qprod = quad[:, 0] * quad[:, 1]  # +1/-1 for corners, 0 for start/goal
    S, G = n_vert - 2, n_vert - 1
    world = grid.grid_units_to_world(pts)
    h = np.hypot(pts[:, 0] - g_u[0], pts[:, 1] - g_u[1])
    g = np.full(n_vert, math.inf)
    g[S] = 0.0
    parent = np.full(n_vert, -1, dtype=np.int64)
    closed = np.zeros(n_vert, dtype=bool)
    heap = [(h[S], S)]
    edges = expansions = 0
    while heap:
        f_u, u = heapq.heappop(heap)
        if closed[u] or f_u > g[u] + h[u] + _TOL:
            continue
        if u == G:
            break
        closed[u] = True
        expansions += 1
        gu = g[u]
        dx = pts[:, 0] - pts[u, 0]
        dy = pts[:, 1] - pts[u, 1]
        dist = np.hypot(dx, dy)
        cand = ~closed & (gu + dist < g - _TOL) & (gu + dist + h <= upper + _TOL)
        dxy = dx * dy
        cand &= ~(dxy * qprod > 0)  # tangent at the head v
        if u != S:
            cand &= ~(dxy * qprod[u] > 0)  # tangent at the tail u
            p = parent[u]
            ax, ay = pts[u, 0] - pts[p, 0], pts[u, 1] - pts[p, 1]
            sx, sy = quad[u]
            cr = ax * dy - ay * dx  # turn p -> u -> v
            # u's blocked cell must lie in the inner angle of the turn, between the rays
            # u -> p (-a) and u -> v (d): cross(-a, s) and cross(s, d) share the sign of cross(-a, d) = -cr
            c1 = -ax * sy + ay * sx  # cross(-a, s)
            c2 = sx * dy - sy * dx  # cross(s, d)
            wraps = (c1 * cr <= 0) & (c2 * cr <= 0) & (cr != 0)
            straight = (cr == 0) & (ax * dx + ay * dy > 0)
            cand &= wraps | straight
        idx = np.flatnonzero(cand)
        if len(idx) == 0:
            continue
        n_checks += len(idx)
        free = _free(checker, np.broadcast_to(world[u], (len(idx), 2)), world[idx])
        idx = idx[free]
        edges += len(idx)
        g[idx] = gu + dist[idx]
        parent[idx] = u
        for v in idx.tolist():
            heapq.heappush(heap, (g[v] + h[v], v))
    if not math.isfinite(g[G]):  # pragma: no cover - the grid A* said reachable
        log.warning("shortest_path: visibility search found no path although grid A* did")
        return done(False, None, edges, expansions)
    chain = [G]
    while chain[-1] != S:
        chain.append(int(parent[chain[-1]]))
    return done(True, pts[chain[::-1]], edges, expansions)


class _Meshes:
    """A grid's navigation meshes: the plain one (no landmarks) and the one with landmark bounds."""

    __slots__ = ("plain", "full", "lock", "unit")

    def __init__(self) -> None:
        self.plain: _core.NavMesh | None = None
        self.full: _core.NavMesh | None = None
        self.lock = threading.Lock()
        self.unit: bool | None = None  # cell units are metres (resolution 1, origin 0): set by the first query


def navmesh(grid: OccupancyGrid) -> _core.NavMesh:
    """
    The navigation mesh of ``grid``'s free space for the next query (cached per grid, read-only).

    The first use builds the plain mesh (no landmarks); the second builds the mesh with landmark
    bounds, which serves every later query. Both give the same exact paths; the landmarks' one-to-all
    searches cost about ten times the plain build (~0.1 s on a 1024^2 city map), which pays only on
    a grid that is queried again. Threads share both meshes; a build runs once, under the grid's lock.
    """
    meshes = derived(grid, ("navmesh",), _Meshes)
    full = meshes.full
    if full is not None:
        return full
    with meshes.lock:
        if meshes.full is not None:
            return meshes.full
        if meshes.plain is None:
            meshes.plain = _core.NavMesh(grid.occupied_u8, landmarks=0)
            return meshes.plain
        meshes.full = _core.NavMesh(grid.occupied_u8)
        return meshes.full


def _free_cell(grid: OccupancyGrid, cell: object) -> tuple[int, int] | None:
    """``cell`` when it is a (col, row) tuple or list of two Python ints naming a free cell of ``grid``, else
    None (then ``grid.check_cell`` validates it, or raises): the common case without NumPy conversions."""
    if type(cell) is tuple or type(cell) is list:
        if len(cell) == 2:
            c, r = cell
            if type(c) is int and type(r) is int:
                occ = grid.occupied
                if 0 <= r < occ.shape[0] and 0 <= c < occ.shape[1] and not occ[r, c]:
                    return c, r
    return None


def _mesh_path(
    grid: OccupancyGrid,
    s_pt: NDArray[np.float64] | None,
    g_pt: NDArray[np.float64] | None,
    s_u: tuple[float, float],
    g_u: tuple[float, float],
    checker: SegmentChecker | None,
    t0: float,
) -> ShortestResult:
    """shortest_path(method="mesh") on validated points (world ``s_pt``, ``g_pt``; ``s_u``, ``g_u`` in cell units;
    ``s_pt``, ``g_pt`` None: the world points of ``s_u``, ``g_u``)."""
    meshes = derived(grid, ("navmesh",), _Meshes)
    mesh = meshes.full if meshes.full is not None else navmesh(grid)
    units, length, expanded, generated, turns, free = mesh.shortest_path(
        float(s_u[0]), float(s_u[1]), float(g_u[0]), float(g_u[1])
    )
    found, n_checks = units is not None, 0
    if units is None:
        path = np.zeros((0, 2))
    else:
        n_checks = len(units) - 1
        if meshes.unit is None:
            meshes.unit = float(grid.resolution) == 1.0 and not np.any(grid.origin)
        # units * 1 + 0 is units (coordinates >= 0: no -0.0)
        path = units if meshes.unit else grid.grid_units_to_world(units)
        if s_pt is not None and g_pt is not None:
            path[0], path[-1] = s_pt, g_pt
        if checker is None:  # the grid's own exact check, in cell units (done by the core with the search)
            if not free:  # pragma: no cover - a bug of the mesh search
                raise RuntimeError("shortest_path: the mesh search returned a colliding path (please report)")
        elif not _free(checker, path[:-1], path[1:]).all():
            log.warning("shortest_path: the segment checker rejects the mesh's shortest path (a checker "
                        "stricter than the grid); no path")
            found, path = False, np.zeros((0, 2))
    return ShortestResult(found, path, float(length) * float(grid.resolution) if found else math.inf,
                          int(mesh.polygons), int(generated), time.perf_counter() - t0, n_checks, int(expanded),
                          int(turns), _MESH)


def _snap(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """Cell-unit coordinates within _TOL of an integer (a grid line) put on it."""
    r = np.round(u)
    return np.where(np.abs(u - r) <= _TOL, r, u)


def _free(checker: SegmentChecker, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
    p = np.ascontiguousarray(p, dtype=np.float64)
    q = np.ascontiguousarray(q, dtype=np.float64)
    if isinstance(checker, BatchSegmentChecker):
        return np.asarray(checker.many(p, q), dtype=bool)
    return np.array([bool(checker(a, b)) for a, b in zip(p, q)], dtype=bool)
