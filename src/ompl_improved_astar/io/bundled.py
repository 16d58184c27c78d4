"""
io/bundled.py
-------------

The maps shipped with the package (``maps/`` in the source tree, package data
``ompl_improved_astar/maps/`` in a wheel) and the **one default query rule**
every command uses when no start and goal are given (``plan``, ``benchmark``,
``reproduce``, the examples).

Lookup order of a bundled map (:func:`bundled_map_path`), first hit wins:

1. the package data folder ``ompl_improved_astar/maps/`` (installed wheels);
2. the source tree's ``maps/`` beside ``src/`` (editable installs, checkouts).

A name may omit its suffix (``paper40`` finds ``paper40.map``, ``warehouse``
finds ``warehouse.yaml``).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import MapFileNotFoundError, QueryError
from ..grid import OccupancyGrid

if TYPE_CHECKING:  # pragma: no cover
    from ..search import SearchResult

__all__ = [
    "BUNDLED_MAP",
    "PAPER_QUERY",
    "bundled_dirs",
    "bundled_map_path",
    "resolve_map_path",
    "default_query",
    "is_paper_map",
]

#: the paper-style 40x40 map of ``reproduce`` (the paper's own map is not published)
BUNDLED_MAP = "paper40.map"
#: start and goal of the paper's experiment on :data:`BUNDLED_MAP`, metres
#: (cell centres near opposite corners)
PAPER_QUERY = ((1.5, 1.5), (38.5, 38.5))
#: suffixes tried, in order, for a bundled name given without one
_SUFFIXES = ("", ".map", ".yaml")
#: default-query candidates: start cells tried, goal cells tried (A* each)
_START_CANDIDATES = 4096
_GOAL_CANDIDATES = 64

Point = tuple[float, float]


def bundled_dirs() -> list[Path]:
    """The folders searched for bundled maps, in lookup order (see the module docstring)."""
    package = Path(__file__).resolve().parents[1]
    return [package / "maps", package.parents[1] / "maps"]


def bundled_map_path(name: str = BUNDLED_MAP) -> Path:
    """
    The file of a bundled map (by base name; the suffix may be omitted).

    Raises
    ------
    MapFileNotFoundError
      No bundled map of that name (the message lists the folders searched).
    """
    base = Path(str(name)).name
    dirs = bundled_dirs()
    for d in dirs:
        for suffix in _SUFFIXES:
            cand = d / f"{base}{suffix}"
            if cand.is_file():
                return cand
    raise MapFileNotFoundError(
        f"bundled map {base!r} not found (looked in: {', '.join(str(d) for d in dirs)})"
    )


def resolve_map_path(spec: str | os.PathLike) -> Path:
    """
    A map named on a command line: an existing path as given, else the
    bundled map of that base name when the name has no folder or its folder
    is ``maps`` (``paper40``, ``maps/paper40.map`` from any working directory).

    Raises
    ------
    MapFileNotFoundError
      Neither a file nor a bundled map.
    """
    p = Path(spec).expanduser()
    if os.path.lexists(p):  # anything there (a folder, a broken link...): the reader says what is wrong
        return p
    if p.parent == Path(".") or p.parent.name == "maps":
        try:
            return bundled_map_path(p.name)
        except MapFileNotFoundError:
            pass
    raise MapFileNotFoundError(f"map {str(spec)!r} does not exist (not a file, nor a bundled map)")


def is_paper_map(grid: OccupancyGrid) -> bool:
    """True iff ``grid`` was loaded from the bundled paper map (by its name, :data:`BUNDLED_MAP`)."""
    return grid.name == BUNDLED_MAP


def _free_cells_nearest(grid: OccupancyGrid, upper_right: bool) -> Iterator[tuple[int, int]]:
    """
    The free (col, row) cells in order of Euclidean distance (in cells) from the
    lower-left (or upper-right) corner cell, ties in row-major order. Searches
    growing corner windows, so the cost is that of the cells nearer than the
    answer (not of the whole grid).
    """
    rows, cols = grid.shape
    occ = grid.occupied
    size, done = 64, 0.0
    while True:
        h, w = min(size, rows), min(size, cols)
        window = occ[rows - h:, cols - w:] if upper_right else occ[:h, :w]
        r, c = np.nonzero(~window)  # row-major
        if upper_right:
            r, c = r + (rows - h), c + (cols - w)
            d = np.hypot(cols - 1 - c, rows - 1 - r)
        else:
            d = np.hypot(c, r)
        whole = h == rows and w == cols
        keep = (d >= done) & (whole | (d < size))  # cells outside the window are >= size away
        order = np.argsort(d[keep], kind="stable")
        for rr, cc in zip(r[keep][order].tolist(), c[keep][order].tolist()):
            yield (cc, rr)
        if whole:
            return
        done = float(size)
        size *= 4


def default_query(
    grid: OccupancyGrid, free: Callable[[float, float], bool] | None = None
) -> tuple[Point, Point]:
    """
    The default start and goal of a map: the one rule of every command.

    * The bundled paper map (:func:`is_paper_map`): the paper's query
      :data:`PAPER_QUERY`, (1.5, 1.5) -> (38.5, 38.5), when both points are
      free.
    * Any other map (or when those points are blocked, e.g. by a robot
      radius): from the free cell centre nearest the lower-left corner to the
      reachable free cell centre nearest the upper-right corner (Euclidean
      distance in cells; reachable by the 8-connected grid search without corner cutting).

    Parameters
    ----------
    grid : OccupancyGrid
      The grid to search (inflated by the robot radius, if any).
    free : callable ``free(x, y) -> bool``, optional
      An extra check of the candidate points (e.g. an FCL disc check).

    Returns
    -------
    ((x, y), (x, y)) metres: start, goal.

    Raises
    ------
    QueryError
      No free start cell, or no reachable goal cell among the candidates.
    """
    from ..search import astar, drop_workspace

    try:
        return _default_query(grid, free, astar)
    finally:
        drop_workspace(grid)  # the reachability searches ran JPS: free its buffers before the plan's A*


def _default_query(
    grid: OccupancyGrid, free: Callable[[float, float], bool] | None, astar: Callable[..., SearchResult]
) -> tuple[Point, Point]:

    def ok(x: float, y: float) -> bool:
        return free is None or bool(free(x, y))

    if is_paper_map(grid):
        try:
            pts = [grid.check_point(q, "default query") for q in PAPER_QUERY]
        except QueryError:
            pts = []
        if pts and all(ok(float(p[0]), float(p[1])) for p in pts):
            (sx, sy), (gx, gy) = PAPER_QUERY
            return (float(sx), float(sy)), (float(gx), float(gy))
    first = None
    for k, cell in enumerate(_free_cells_nearest(grid, upper_right=False)):
        if k >= _START_CANDIDATES:
            break
        centre = grid.cell_to_world(cell)
        if ok(float(centre[0]), float(centre[1])):
            first = cell
            break
    if first is None:
        raise QueryError(f"map {grid.name!r}: no free cell for a default start")
    s = grid.cell_to_world(first)
    tried = 0
    for cell in _free_cells_nearest(grid, upper_right=True):
        if cell == first:
            continue
        g = grid.cell_to_world(cell)
        if not ok(float(g[0]), float(g[1])):
            continue
        if astar(grid, first, cell, cells=True, algorithm="jps").found:  # jps: same reachability, faster
            return (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))
        tried += 1
        if tried >= _GOAL_CANDIDATES:
            break
    raise QueryError(f"map {grid.name!r}: no default query (the corners are not connected)")
