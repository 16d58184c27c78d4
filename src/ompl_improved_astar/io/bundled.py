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
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import MapFileNotFoundError, QueryError
from ..grid import OccupancyGrid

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
    if p.exists():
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
      distance in cells, 8-connected grid A* as the reachability test).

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
    from ..search import astar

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
    cells = np.argwhere(~grid.occupied)[:, ::-1]  # (col, row)
    centres = grid.cell_to_world(cells) if len(cells) else np.zeros((0, 2))
    rows, cols = grid.shape
    d_start = np.hypot(cells[:, 0], cells[:, 1])
    d_goal = np.hypot(cols - 1 - cells[:, 0], rows - 1 - cells[:, 1])

    def ok_cell(k: int) -> bool:
        return ok(float(centres[k, 0]), float(centres[k, 1]))

    order = np.argsort(d_start, kind="stable")[:_START_CANDIDATES]
    start = next((int(k) for k in order if ok_cell(int(k))), None)
    if start is None:
        raise QueryError(f"map {grid.name!r}: no free cell for a default start")
    tried = 0
    for k in np.argsort(d_goal, kind="stable"):
        k = int(k)
        if k == start or not ok_cell(k):
            continue
        if astar(grid, cells[start], cells[k], cells=True).found:
            s, g = centres[start], centres[k]
            return (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))
        tried += 1
        if tried >= _GOAL_CANDIDATES:
            break
    raise QueryError(f"map {grid.name!r}: no default query (the corners are not connected)")
