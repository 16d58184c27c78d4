"""
checkers.py
-----------

Segment checkers of the NumPy layer (the :class:`~ompl_improved_astar.typed.SegmentChecker`
protocol): :class:`GridSegmentChecker`, the exact grid line of sight, and
:func:`make_segment_checker`, the factory of the grid or FCL backend by name.
The OMPL-side checkers (through a ``SpaceInformation``) live in
:mod:`ompl_improved_astar.base`.
"""

from __future__ import annotations

import math

import numpy as np

from . import _core
from ._checks import non_negative
from .errors import InputError
from .grid import OccupancyGrid
from .typed import ArrayLike, NDArray, Number, PointLike, SegmentChecker

__all__ = ["GridSegmentChecker", "make_segment_checker", "BACKENDS"]

#: segment-checker backends of :func:`make_segment_checker`
BACKENDS = ("grid", "fcl")


class GridSegmentChecker:
    """
    Exact line of sight on an occupancy grid, as a segment checker.

    ``checker(p, q)`` is True iff the closed segment between world points p
    and q avoids the interior of every obstacle cell and every corner shared
    by two diagonally touching obstacle cells (touching an obstacle edge from
    outside is free; outside the grid is an obstacle). Coordinates within
    1e-9 cells of a grid line count as on it.

    Thread-safe (stateless apart from the counter ``checks``).
    """

    def __init__(self, grid: OccupancyGrid) -> None:
        self.grid = grid
        self.checks = 0
        self._x0, self._y0 = (float(v) for v in grid.origin)
        self._res = float(grid.resolution)
        # cell units are the world coordinates themselves ((p - 0) / 1 == p exactly): no copy
        self._identity = self._x0 == 0.0 and self._y0 == 0.0 and self._res == 1.0

    def __call__(self, p: PointLike, q: PointLike) -> bool:
        self.checks += 1
        x0, y0, res = self._x0, self._y0, self._res
        return _core.segment_free(
            self.grid.occupied_u8,
            (float(p[0]) - x0) / res, (float(p[1]) - y0) / res,
            (float(q[0]) - x0) / res, (float(q[1]) - y0) / res,
        )

    def many(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, True = free."""
        a = self._units(np.atleast_2d(p))
        b = self._units(np.atleast_2d(q))
        if a.shape == b.shape and a.ndim == 2 and a.shape[1] == 2:
            segs = np.empty((len(a), 4))  # the rows of hstack([a, b]), without its checks
            segs[:, :2] = a
            segs[:, 2:] = b
        else:
            segs = np.ascontiguousarray(np.hstack([a, b]), dtype=np.float64)
        self.checks += len(segs)
        return np.asarray(_core.segments_free(self.grid.occupied_u8, segs))

    def point_free(self, p: PointLike) -> bool:
        """True iff the world point is not in an obstacle (same rules as segments)."""
        a = self.grid.world_to_grid_units(p)
        return _core.point_free(self.grid.occupied_u8, float(a[0]), float(a[1]))

    def prune(self, points: ArrayLike) -> NDArray[np.int64]:
        """Compiled version of the paper's one-way pruning; returns the kept indices."""
        u = np.ascontiguousarray(self.grid.world_to_grid_units(points), dtype=np.float64)
        kept, checks, complete = _core.prune(self.grid.occupied_u8, u)
        if not complete:
            raise InputError(
                f"path is not collision-free: no collision-free segment leaves point {kept[-1]}"
            )
        self.checks += int(checks)
        return np.asarray(kept, dtype=np.int64)

    def clearance(self, points: ArrayLike, max_dist: float = math.inf, border: bool = False) -> NDArray[np.float64]:
        """
        Exact distance (metres) from each segment of a polyline to the nearest
        obstacle cell, capped at ``max_dist``; ``border`` also counts the area
        outside the grid as obstacle. One point gives that point's clearance.
        """
        u = self._units(points)
        return np.asarray(_core.polyline_clearance(self.grid.occupied_u8, u, self._cap(max_dist), bool(border))) * self.grid.resolution

    def min_clearance(self, points: ArrayLike, max_dist: float = math.inf, border: bool = False) -> float:
        """
        The smallest of :meth:`clearance` (metres), found coarse to fine: a
        pass over ~64 spread segments bounds the distance, then each segment is
        searched only up to the best distance so far (a long curve through open
        space no longer pays a wide search per sample before it first nears an
        obstacle). The same value as the minimum of :meth:`clearance`.
        """
        u = self._units(points)
        d = _core.path_min_clearance(self.grid.occupied_u8, u, self._cap(max_dist), bool(border))
        return float(d) * self.grid.resolution

    def _units(self, points: ArrayLike) -> NDArray[np.float64]:
        """World points -> a C-contiguous float64 array in cell units."""
        if self._identity:
            return np.ascontiguousarray(points, dtype=np.float64)
        return np.ascontiguousarray(self.grid.world_to_grid_units(points), dtype=np.float64)

    def _cap(self, max_dist: float) -> float:
        """A clearance cap in cells; no obstacle lies farther than twice the grid's larger side."""
        if math.isfinite(max_dist):
            return max_dist / self.grid.resolution
        return float(max(self.grid.shape) * 2)


def make_segment_checker(
    grid: OccupancyGrid,
    backend: str = "grid",
    radius: Number = 0.0,
    height: Number = 1.0,
) -> SegmentChecker:
    """
    A segment checker for ``grid``: the exact grid line of sight or the FCL swept disc.

    Parameters
    ----------
    grid : OccupancyGrid
      The raw (not inflated) map.
    backend : {"grid", "fcl"}
      ``"grid"``: :class:`GridSegmentChecker` on ``grid.inflate(radius)``
      (cell-centre inflation); ``"fcl"``: ``FclSegmentChecker`` of a disc of
      ``radius`` over the grid's extruded world (needs python-fcl).
    radius : float, metres
      Robot radius, >= 0.
    height : float, metres
      Extrusion height for the FCL world.

    Raises
    ------
    InputError
      Unknown backend (the message lists the valid ones), bad radius or height.
    """
    if backend not in BACKENDS:
        raise InputError(f"`backend` must be one of {', '.join(BACKENDS)}, got {backend!r}")
    r = non_negative(radius, "radius")
    if backend == "grid":
        return GridSegmentChecker(grid.inflate(r) if r > 0.0 else grid)
    from .fcl import FclSegmentChecker, FclWorld
    return FclSegmentChecker(FclWorld.from_grid(grid, height), r)
