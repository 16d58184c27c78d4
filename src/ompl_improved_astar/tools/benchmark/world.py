"""
world.py
--------

The world every planner of a work unit plans against (the map, the map
inflated by the robot radius, the exact checks of the collision backend),
built once per process and cached per (map, radius, backend): a worker runs
many units of the same problem.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...checkers import GridSegmentChecker
from ...grid import OccupancyGrid
from ...io import load_map

if TYPE_CHECKING:  # pragma: no cover
    from ...fcl import FclSegmentChecker, FclWorld

__all__ = ["BenchmarkWorld", "load_grid", "world"]

_GRIDS: dict[str, OccupancyGrid] = {}
_WORLDS: dict[tuple[str, float, str], BenchmarkWorld] = {}


def load_grid(path: str) -> OccupancyGrid:
    """The map at ``path`` (absolute), loaded once per process."""
    g = _GRIDS.get(path)
    if g is None:
        g = _GRIDS[path] = load_map(path)
    return g


class BenchmarkWorld:
    """
    The world every planner of a unit plans against.

    Attributes
    ----------
    raw : OccupancyGrid
      The map.
    grid : OccupancyGrid
      The map inflated by the robot radius (what the grid planners search and,
      with the "grid" backend, what is checked).
    exact : segment checker
      The exact segment checker of the backend ("grid": line of sight on
      ``grid``; "fcl": the FCL swept disc of ``radius`` over the raw
      obstacles).
    point_free : callable ``(x, y) -> bool``
      Its state check.
    clearance : segment checker
      The checker whose ``min_clearance`` gives the centre line's distance to
      the raw obstacles.
    fcl : FclWorld or None
      The FCL world ("fcl" backend only).
    """

    def __init__(self, map_path: str, radius: float, collision: str = "grid") -> None:
        raw = load_grid(map_path)
        self.raw = raw
        self.grid = raw.inflate(radius) if radius > 0 else raw
        self.radius = radius
        self.collision = collision
        self.fcl: FclWorld | None = None
        self.exact: GridSegmentChecker | FclSegmentChecker
        self.clearance: GridSegmentChecker | FclSegmentChecker
        if collision == "fcl":
            from ...fcl import FclSegmentChecker, FclWorld

            self.fcl = FclWorld.from_grid(raw)
            self.exact = FclSegmentChecker(self.fcl, radius)
            self.clearance = FclSegmentChecker(self.fcl, 0.0)
            pf = self.exact.point_free

            def point_free(x: float, y: float) -> bool:
                return pf((x, y))

        else:
            from ... import _core

            self.exact = GridSegmentChecker(self.grid)
            self.clearance = GridSegmentChecker(raw) if radius > 0 else self.exact
            occ = self.grid.occupied_u8
            (x0, y0), res = self.grid.origin, self.grid.resolution

            def point_free(x: float, y: float) -> bool:
                return _core.point_free(occ, (x - x0) / res, (y - y0) / res)

        self.point_free = point_free


def world(map_path: str, radius: float, collision: str = "grid") -> BenchmarkWorld:
    """The cached :class:`BenchmarkWorld` of (map, radius, backend)."""
    key = (map_path, float(radius), collision)
    w = _WORLDS.get(key)
    if w is None:
        w = _WORLDS[key] = BenchmarkWorld(map_path, radius, collision)
    return w
