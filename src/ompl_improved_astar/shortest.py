"""
shortest.py
-----------

The exact Euclidean shortest path of a point robot on an occupancy grid: the
measuring stick for "near the true shortest". NumPy layer.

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

Method: A* with the Euclidean heuristic over the visibility graph of those
corners plus start and goal. The graph is implicit and its edges are checked
lazily, when their tail vertex is expanded, in one ``checker.many`` batch per
expansion, and only the edges that could still matter:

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
costs one compiled A* and no visibility checks.

Complexity: with K corners and E expanded vertices (E <= K + 1, a small
fraction on open maps), time is O(E K) NumPy work plus at most O(E K)
segment checks of O(segment length in cells) each (a blocked segment stops at
its first blocked cell), memory O(K + grid). Measured on this project's
2-core machine (``benchmarks/near_shortest.py``, mean per query): the 40x40
and 49x49 maps about 1 ms, random-64-64-20 (~1650 corners) about 5 ms,
64room_005 (512x512, ~360 corners) about 20 ms, most of it the grid A*
bound, Paris_1_256 (~3000 corners) about 50 ms (slowest seen 0.45 s).

Limits: no spatial index is used, so each expansion is an O(K) array pass
plus a batch of checks to every still-promising corner. Maps with many corners
*and* long detours are slow: Paris_1_1024 (~11600 corners) takes 0.2-6 s per
query, maze512-1-0 (~49000 corners, 1-cell corridors, where almost every
corner stays promising) about two minutes and ~10^8 segment checks per long
query. The answer is exact up to floating point: lattice corners are exact
integers in cell units, the checker treats points within 1e-9 cells of a grid
line as on it. It is the shortest path of a point robot: inflate the grid
first for a disc robot (then it is the shortest path among the inflated
grid's cells, not among the exact Minkowski sum of the obstacles).

>>> import numpy as np
>>> from ompl_improved_astar import OccupancyGrid
>>> from ompl_improved_astar.shortest import shortest_path
>>> occ = np.zeros((10, 10), bool); occ[3:7, 3:7] = True   # one 4x4 block
>>> r = shortest_path(OccupancyGrid(occ), (1.5, 5.0), (8.5, 5.0))
>>> r.found, round(r.length, 9)          # 2 * hypot(1.5, 2) + 4
(True, 9.0)
"""

from __future__ import annotations

import heapq
import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from .checkers import GridSegmentChecker
from .errors import QueryError
from .grid import OccupancyGrid
from .search import astar
from .typed import ArrayLike, BatchSegmentChecker, NDArray, SegmentChecker

__all__ = ["ShortestResult", "shortest_path", "convex_corners"]

log = logging.getLogger(__name__)

#: slack (cell units) of the distance comparisons; lattice corners are exact integers
_TOL = 1e-9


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
      Vertices of the visibility graph (convex corners + start + goal).
    edges : int
      Edges found free and relaxed by the search (a lazily explored part of
      the visibility graph).
    time_s : float
      Wall time, seconds (the grid A* bound included).
    checks : int
      Segment checks done (visibility checks, the straight line and the
      check of the A* bound path).
    expansions : int
      Vertices expanded by the A* over the visibility graph.
    """

    found: bool
    path: NDArray[np.float64]
    length: float
    vertices: int
    edges: int
    time_s: float
    checks: int = 0
    expansions: int = 0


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
      Used for the visibility checks (its ``many`` if it has one, else one
      call per segment), default ``GridSegmentChecker(grid)``. It must
      implement the grid's blocked set, because the candidate corners are
      derived from the grid; pass one to share its ``checks`` counter.

    Returns
    -------
    ShortestResult

    Raises
    ------
    QueryError
      Start or goal not finite, outside the grid, in an occupied cell, or on
      a blocked point (a pinch corner).
    """
    t0 = time.perf_counter()
    exact = GridSegmentChecker(grid)
    if checker is None:
        checker = exact
    if cells:
        s_pt = grid.cell_to_world(grid.check_cell(start, "start"))
        g_pt = grid.cell_to_world(grid.check_cell(goal, "goal"))
    else:
        s_pt = grid.check_point(start, "start")
        g_pt = grid.check_point(goal, "goal")
    for pt, what in ((s_pt, "start"), (g_pt, "goal")):
        if not exact.point_free(pt):
            raise QueryError(f"{what} ({pt[0]:g}, {pt[1]:g}) lies on a blocked point (a diagonal pinch corner)")
    res = float(grid.resolution)
    n_checks = 1
    corners, quadrant = convex_corners(grid.occupied)
    n_vert = len(corners) + 2

    def done(found, path_units, edges=0, expansions=0):
        if not found:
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
