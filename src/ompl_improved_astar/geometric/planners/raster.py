"""
raster.py
---------

The grid a grid planner searches when it is not given one: the space
information's validity checker sampled at cell centres (:func:`rasterize`),
and the check of the ``grid`` / ``world`` arguments the planners take.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from ompl import base as ob

from ..._checks import positive
from ...base.spaces import set_state, space_bounds, space_kind
from ...errors import InputError
from ...grid import OccupancyGrid

log = logging.getLogger(__name__)

__all__ = ["rasterize", "DEFAULT_RESOLUTION", "RASTER_CELLS_PER_EXTENT", "MAX_RASTER_CELLS"]

#: rasterisation resolution, metres per cell; 0 means automatic: the step at which the
#: space information checks motions (si.getStateValidityCheckingResolution() x
#: si.getMaximumExtent(), the spacing of OMPL's DiscreteMotionValidator's samples), but
#: at least RASTER_CELLS_PER_EXTENT cells along the longer side of the bounds
DEFAULT_RESOLUTION = 0.0
RASTER_CELLS_PER_EXTENT = 200
#: a raster larger than this many cells is refused (InputError naming `resolution`): it
#: would take minutes of isValid calls and gigabytes for the A* workspace (about 10 bytes / cell)
MAX_RASTER_CELLS = 20_000_000



def rasterize(
    si: ob.SpaceInformation, resolution: float, ptc: Callable[[], bool] | None = None
) -> OccupancyGrid | None:
    """
    An occupancy grid sampled from a space information's validity checker.

    A cell is occupied iff the state at its centre (heading 0 for SE2) is out
    of bounds or invalid. Cells cover the space's position bounds from the
    lower corner; the last row / column may stick out past the upper bound
    (their centres outside the bounds are then occupied).

    Parameters
    ----------
    si : ompl.base.SpaceInformation
      R2 or SE2, with finite bounds and a state validity checker.
    resolution : float, metres
      Cell side, > 0.
    ptc : callable or None
      Checked once per row; if it returns True the raster is abandoned.

    Returns
    -------
    grid : OccupancyGrid or None
      None when ``ptc`` fired.

    Raises
    ------
    InputError
      A resolution that is not > 0, or one that gives more than
      ``MAX_RASTER_CELLS`` cells.
    """
    kind = space_kind(si)
    (x0, y0), (x1, y1) = space_bounds(si)
    res = positive(resolution, "resolution")
    cols = max(1, int(math.ceil((x1 - x0) / res - 1e-9)))
    rows = max(1, int(math.ceil((y1 - y0) / res - 1e-9)))
    if rows * cols > MAX_RASTER_CELLS:
        raise InputError(
            f"`resolution` {res:g} m gives a {cols} x {rows} raster of the bounds "
            f"({rows * cols:.3g} cells, more than {MAX_RASTER_CELLS:.3g}); use a coarser "
            "resolution or pass the grid"
        )
    occ = np.ones((rows, cols), dtype=bool)
    st = si.allocState()
    xs = x0 + (np.arange(cols) + 0.5) * res
    inb = si.satisfiesBounds
    valid = si.isValid
    for r in range(rows):
        if ptc is not None and ptc():
            return None
        y = y0 + (r + 0.5) * res
        row = occ[r]
        for c in range(cols):
            set_state(st, (xs[c], y, 0.0), kind)
            row[c] = not (inb(st) and valid(st))
    return OccupancyGrid(occ, res, (x0, y0), name="rasterised validity checker")


def _check_grid_world(grid: Any, world: Any) -> tuple[OccupancyGrid | None, Any]:
    """The planners' ``grid`` / ``world`` arguments, checked (both may be None)."""
    if grid is not None and not isinstance(grid, OccupancyGrid):
        raise InputError(f"`grid` must be an OccupancyGrid or None, got {type(grid).__name__}")
    if world is not None:
        from ...fcl import FclWorld

        if not isinstance(world, FclWorld):
            raise InputError(
                f"`world` must be a collision.FclWorld or None, got {type(world).__name__}"
            )
    return grid, world
