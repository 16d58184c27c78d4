"""
collision.py
------------

Deprecated: moved to :mod:`ompl_improved_astar.fcl` (``FclWorld``,
``FclSegmentChecker``, the polygon geometry) and
:mod:`ompl_improved_astar.checkers` (``make_segment_checker``); this alias
goes in 0.3.
"""

from __future__ import annotations

from .errors import InputError, MissingDependencyError
from .fcl import *  # noqa: F403
from .fcl import FclSegmentChecker, FclWorld
from .fcl import __all__ as _fcl_all
from .fcl import check_radius as _check_radius  # noqa: F401  (old private name, used by adapters)
from .grid import OccupancyGrid
from .typed import Number, SegmentChecker

try:  # the factory lives in checkers.py (NumPy layer); keep a copy until it does
    from .checkers import BACKENDS, make_segment_checker
except ImportError:  # pragma: no cover - removed once checkers.py owns it
    #: Segment-checker backends of :func:`make_segment_checker`.
    BACKENDS = ("grid", "fcl")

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


__all__ = [*_fcl_all, "make_segment_checker", "MissingDependencyError", "BACKENDS"]
