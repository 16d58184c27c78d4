"""
_options.py
-----------

Command-line options shared by the planning subcommands (plan, scenarios),
and the one place they are turned into library calls.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TypedDict

from .. import defaults
from .._checks import integer, non_negative, positive
from ..errors import InputError
from ..grid import OccupancyGrid
from ..search import ALGORITHMS, CONNECTIVITIES, HEURISTICS
from ..simplify import PRUNING_MODES
from ..typed import ClearanceChecker, PruningMode, SegmentChecker


def add_planning_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("search")
    g.add_argument("--connectivity", type=int, choices=CONNECTIVITIES, default=defaults.CONNECTIVITY,
                   help="grid moves per cell (default %(default)s)")
    g.add_argument("--heuristic", choices=HEURISTICS, default=defaults.HEURISTIC,
                   help="A* heuristic (default %(default)s, the paper's)")
    g.add_argument("--corner-cutting", action="store_true", help="allow diagonal moves past one obstacle corner")
    g.add_argument("--algorithm", choices=ALGORITHMS, default=None,
                   help=f"grid search; default {defaults.ALGORITHM} (jump point search: the same optimal length as "
                   "A*, much faster on large maps) where it applies (8-connected, no corner cutting), else astar")
    g.add_argument("--radius", type=float, default=0.0, metavar="R", help="robot radius in metres (default 0); grid: cells inflated by R, fcl: exact disc of radius R")
    g = p.add_argument_group("improved A*")
    g.add_argument("--bisection", type=int, default=defaults.BISECTION_FACTOR, metavar="K",
                   help="bisection factor k (default %(default)s, the paper's)")
    g.add_argument("--pruning", choices=(*PRUNING_MODES, PruningMode.TAUT.value), default=defaults.PRUNING,
                   help="paper: bisect, prune forward, bisect, prune backward; repeat: until the length stops "
                   "improving; taut: the path pulled tight, bending only at obstacle corners")
    g.add_argument("--no-smoothing", action="store_true", help="skip the cubic B-spline stage")
    g.add_argument("--spacing", type=float, default=None, metavar="S", help="B-spline sample spacing in metres (default 0.25 cell)")
    g.add_argument("--collision", choices=("grid", "fcl"), default="grid",
                   help="segment checks: exact grid line of sight, or FCL swept disc against extruded meshes")
    g = p.add_argument_group("exact optimum")
    g.add_argument("--shortest", action="store_true",
                   help="add the stage 'shortest': the exact any-angle (Euclidean) shortest path on the "
                   "(inflated) grid, the optimum the other stages are measured against")


def check_planning_options(args: argparse.Namespace) -> None:
    """Reject bad option values before any work starts."""
    non_negative(args.radius, "--radius")
    integer(args.bisection, "--bisection", minimum=1)
    if args.spacing is not None:
        positive(args.spacing, "--spacing")


def make_checker(args: argparse.Namespace, grid: OccupancyGrid, raw_grid: OccupancyGrid) -> SegmentChecker:
    """The segment checker the options ask for (grid: inflated grid; fcl: disc of --radius on raw obstacles)."""
    from ..checkers import GridSegmentChecker, make_segment_checker

    if args.collision == "grid":
        return GridSegmentChecker(grid)
    return make_segment_checker(raw_grid, backend="fcl", radius=args.radius)


def clearance_checker(
    args: argparse.Namespace, raw_grid: OccupancyGrid, checker: SegmentChecker
) -> SegmentChecker | None:
    """
    What ``min_clearance`` is measured with: the distance from the path (the
    robot's centre line) to the *map's* obstacles. The grid backend plans on
    the inflated grid, so it measures on the raw one; FCL already measures
    its disc's centre line against the raw obstacles.
    """
    from ..checkers import GridSegmentChecker

    if args.collision == "grid" and args.radius > 0:
        return GridSegmentChecker(raw_grid)
    return checker if isinstance(checker, ClearanceChecker) else None


class PlanningKwargs(TypedDict):
    """The keyword arguments of :func:`~ompl_improved_astar.pipeline.plan` set by the planning options."""

    connectivity: int
    heuristic: str
    corner_cutting: bool
    algorithm: str | None
    bisection_factor: int
    pruning: str
    smoothing: bool
    spacing: float | None
    shortest: bool


def planning_kwargs(args: argparse.Namespace) -> PlanningKwargs:
    return PlanningKwargs(
        connectivity=args.connectivity,
        heuristic=args.heuristic,
        corner_cutting=args.corner_cutting,
        algorithm=args.algorithm,
        bisection_factor=args.bisection,
        pruning=args.pruning,
        smoothing=not args.no_smoothing,
        spacing=args.spacing,
        shortest=args.shortest,
    )


def check_output_file(path: str, what: str, suffixes: tuple[str, ...] | None = None,
                      inputs: tuple[str, ...] = ()) -> Path:
    """
    An output file we can write: its folder exists and is writable, it is not
    one of the ``inputs`` (which it would overwrite); optional suffix check.
    """
    p = Path(path)
    for src in inputs:
        if p.exists() and Path(src).exists() and p.resolve() == Path(src).resolve():
            raise InputError(f"{what} {str(p)!r} is the input file {str(src)!r}; it would be overwritten")
    if suffixes and p.suffix.lower() not in suffixes:
        raise InputError(f"{what} {str(p)!r} must end in {' or '.join(suffixes)}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"{what} {str(p)!r}: folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise InputError(f"{what} {str(p)!r}: folder {str(parent)!r} is not writable")
    if p.is_dir():
        raise InputError(f"{what} {str(p)!r} is a folder")
    return p


def check_output_dir(path: str, what: str) -> Path:
    """An output folder we can create or write into (checked before any work starts)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{what} {str(p)!r} exists and is not a folder")
    existing = p
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(f"{what} {str(p)!r}: {str(existing)!r} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(f"{what} {str(p)!r}: folder {str(existing)!r} is not writable")
    return p


def make_output_dir(path: Path, what: str) -> Path:
    """Create an output folder (and its parents); an OSError becomes an InputError naming it."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{what} {str(path)!r}: cannot create the folder ({exc.strerror or exc})") from None
    return path
