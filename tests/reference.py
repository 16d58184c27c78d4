"""
reference.py
------------

Independent, slow reference implementations for tests: exact segment and
point checks on an occupancy grid built from shapely geometry (not from the
compiled core's walk), and a plain-Python A*.

Points are in cell units (x = col, y = row). The blocked set is the interior
of the union of the closed obstacle squares (cells outside the grid count as
obstacles) plus every lattice point shared by two diagonally touching
obstacle cells. Like the library (which treats coordinates within 1e-9 cells
of a grid line as on it), contacts closer than ``SNAP`` = 1e-9 cells count as
touching: the interior test uses the union shrunk by SNAP, and a pinch corner
blocks a segment passing within SNAP of it.
"""

from __future__ import annotations

import heapq
import math
from functools import lru_cache

import numpy as np
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union

SNAP = 1e-9


class ReferenceWorld:
    """Shapely model of a grid's blocked set (with a one-cell obstacle frame outside)."""

    def __init__(self, occupied):
        occ = np.asarray(occupied, dtype=bool)
        self.occ = occ
        rows, cols = occ.shape
        padded = np.ones((rows + 2, cols + 2), dtype=bool)
        padded[1:-1, 1:-1] = occ
        self.padded = padded
        boxes = [box(c - 1, r - 1, c, r) for r, c in zip(*np.nonzero(padded))]
        self.union = unary_union(boxes)  # the exact closed obstacle union
        # shrunk by SNAP (mitred, so shared edges between obstacle cells stay inside)
        self.core = self.union.buffer(-SNAP, join_style=2)
        pinch = []
        for r in range(0, rows + 1):
            for c in range(0, cols + 1):
                bl, br = self.blocked(c - 1, r - 1), self.blocked(c, r - 1)
                tl, tr = self.blocked(c - 1, r), self.blocked(c, r)
                if (bl and tr) or (br and tl):
                    pinch.append((c, r))
        self.pinch = pinch

    def blocked(self, c: int, r: int) -> bool:
        rows, cols = self.occ.shape
        if not (0 <= c < cols and 0 <= r < rows):
            return True
        return bool(self.occ[r, c])

    def _meets_interior(self, geom) -> bool:
        # DE-9IM: interior or boundary of `geom` meets the interior of the (shrunk) union
        m = geom.relate(self.core)
        return m[0] != "F" or m[3] != "F"

    def point_free(self, p) -> bool:
        x, y = float(p[0]), float(p[1])
        if any(abs(x - cx) <= SNAP and abs(y - cy) <= SNAP for cx, cy in self.pinch):
            return False
        return not self._meets_interior(Point(x, y))

    def segment_free(self, p, q) -> bool:
        p = (float(p[0]), float(p[1]))
        q = (float(q[0]), float(q[1]))
        if p == q:
            return self.point_free(p)
        line = LineString([p, q])
        if self._meets_interior(line):
            return False
        for cx, cy in self.pinch:
            if _on_segment(cx, cy, p, q):
                return False
        return True


def _on_segment(cx, cy, p, q, tol=SNAP) -> bool:
    """True iff the point (cx, cy) lies within ``tol`` of the closed segment p-q."""
    (x0, y0), (x1, y1) = p, q
    dx, dy = x1 - x0, y1 - y0
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((cx - x0) * dx + (cy - y0) * dy) / L2))
    return math.hypot(x0 + t * dx - cx, y0 + t * dy - cy) <= tol


@lru_cache(maxsize=32)
def _world_cached(key):
    shape, data = key
    return ReferenceWorld(np.frombuffer(data, dtype=bool).reshape(shape))


def reference_world(occupied) -> ReferenceWorld:
    occ = np.ascontiguousarray(occupied, dtype=bool)
    return _world_cached((occ.shape, occ.tobytes()))


def reference_segment_free(occupied, p, q) -> bool:
    """Exact reference: the closed segment p-q (cell units) avoids the blocked set."""
    return reference_world(occupied).segment_free(p, q)


def reference_point_free(occupied, p) -> bool:
    return reference_world(occupied).point_free(p)


def reference_astar_cost(occupied, start, goal, connectivity=8, corner_cutting=False) -> float:
    """Plain Dijkstra (no heuristic) cost between (col, row) cells; inf if unreachable."""
    occ = np.asarray(occupied, dtype=bool)
    rows, cols = occ.shape

    def free(c, r):
        return 0 <= c < cols and 0 <= r < rows and not occ[r, c]

    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if connectivity == 8:
        moves += [(1, 1), (-1, 1), (1, -1), (-1, -1)]
    dist = {tuple(start): 0.0}
    heap = [(0.0, tuple(start))]
    goal = tuple(goal)
    while heap:
        d, (c, r) = heapq.heappop(heap)
        if (c, r) == goal:
            return d
        if d > dist.get((c, r), math.inf):
            continue
        for dc, dr in moves:
            nc, nr = c + dc, r + dr
            if not free(nc, nr):
                continue
            if dc and dr:
                a, b = free(c + dc, r), free(c, r + dr)
                if not ((a or b) if corner_cutting else (a and b)):
                    continue
                step = math.sqrt(2.0)
            else:
                step = 1.0
            nd = d + step
            if nd < dist.get((nc, nr), math.inf):
                dist[(nc, nr)] = nd
                heapq.heappush(heap, (nd, (nc, nr)))
    return math.inf


class PlainGridChecker:
    """
    The library's exact grid checker seen as a plain batch checker (``__call__``
    and ``many`` only, no ``grid`` / compiled ``prune``): forces the NumPy loops
    of pruning and smoothing, the oracle the compiled paths are compared with.
    """

    def __init__(self, grid):
        from ompl_improved_astar.checkers import GridSegmentChecker

        self.inner = GridSegmentChecker(grid)

    def __call__(self, p, q):
        return self.inner(p, q)

    def many(self, p, q):
        return self.inner.many(p, q)
