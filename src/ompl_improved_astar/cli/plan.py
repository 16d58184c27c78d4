"""
plan.py
-------

``ompl-improved-astar plan MAP --start X Y --goal X Y``: A*, improved A* and
the smoothed path on one map (``--shortest``: and the exact optimum), as a
human summary or one JSON object.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Callable
from pathlib import Path

from .._checks import positive
from ..errors import InputError, QueryError
from ..grid import OccupancyGrid
from ..io import IMAGE_SUFFIXES, default_query, load_map, resolve_map_path
from ..typed import PointChecker, SegmentChecker, StageName
from . import EXIT_NO_PATH, EXIT_OK
from ._options import (
    add_planning_options,
    check_output_file,
    check_planning_options,
    clearance_checker,
    make_checker,
    planning_kwargs,
)

log = logging.getLogger(__name__)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "plan",
        help="plan a path on a map (A*, improved A*, smoothed)",
        description="Plan between two points of a map with A*, then bisection + two-way pruning "
        "(improved A*) and cubic B-spline smoothing. Maps: ROS map_server .yaml, Moving AI .map, "
        ".png/.pgm images.",
    )
    p.add_argument("map", help="map file (.yaml, .map, .png, .pgm) or a bundled map's name (paper40, warehouse)")
    p.add_argument("--start", nargs=2, type=float, metavar=("X", "Y"),
                   help="start, world metres (default: the map's default query, see --goal)")
    p.add_argument("--goal", nargs=2, type=float, metavar=("X", "Y"),
                   help="goal, world metres (default, with --start: paper40 the paper's (1.5, 1.5) -> (38.5, 38.5); "
                   "other maps the free cell nearest the lower-left corner -> the reachable one nearest the "
                   "upper-right corner)")
    p.add_argument("--cells", action="store_true", help="read --start/--goal as (col, row) cells; plan between cell centres")
    p.add_argument("--resolution", type=float, default=None,
                   help="metres per cell of a plain image map (.png/.pgm without its YAML; default 1)")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    p.add_argument("--plot", metavar="FILE.png", help="draw the map and the paths into a PNG file")
    add_planning_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..pipeline import plan

    check_planning_options(args)
    if (args.start is None) != (args.goal is None):
        raise InputError("give both --start and --goal, or neither (then the map's default query is used)")
    map_path = resolve_map_path(args.map)
    if args.resolution is not None:
        positive(args.resolution, "--resolution")
        if map_path.suffix.lower() not in IMAGE_SUFFIXES:
            raise InputError(
                f"--resolution applies to plain image maps only; {map_path.name} sets its own "
                f"({'the YAML resolution key' if map_path.suffix.lower() in ('.yaml', '.yml') else '1 m per cell'})"
            )
    plot_path = check_output_file(args.plot, "--plot", (".png",), inputs=_inputs(map_path)) if args.plot else None
    _hint_yaml(map_path)
    raw = load_map(map_path, args.resolution)
    grid = raw.inflate(args.radius)
    checker = make_checker(args, grid, raw)
    if args.start is None:
        start, goal = default_query(grid, _free_fn(checker))
        cells = False
    else:
        start, goal, cells = args.start, args.goal, args.cells
    try:
        result = plan(grid, start, goal, cells=cells, checker=checker,
                      clearance_checker=clearance_checker(args, raw, checker), radius=args.radius,
                      **planning_kwargs(args))
    except QueryError as exc:
        if args.radius > 0:  # say why a free-looking cell is "occupied"
            raise QueryError(f"{exc} (obstacles inflated by --radius {args.radius:g} m)") from None
        raise
    record = result.to_dict()
    if plot_path is not None:
        from ..plot import plot_plan

        title = (raw.name or str(args.map)) + (f" (robot radius {args.radius:g} m)" if args.radius > 0 else "")
        plot_plan(grid, result, plot_path, title=title, raw=raw if args.radius > 0 else None)
    if args.json:
        sys.stdout.write(json.dumps(record) + "\n")
    else:
        sys.stdout.write(format_summary(record, raw) + "\n")
    if not result.found:
        print(
            f"ompl-improved-astar plan: no path exists from {_xy(record['start'])} to {_xy(record['goal'])} "
            f"on {raw.name} (A* expanded {record['astar']['expansions']} cells)",
            file=sys.stderr,
        )
        return EXIT_NO_PATH
    return EXIT_OK


def _free_fn(checker: SegmentChecker) -> Callable[[float, float], bool] | None:
    """The point test of the checker (the FCL disc), for the default query's candidates."""
    if isinstance(checker, PointChecker):
        return lambda x, y: bool(checker.point_free((x, y)))
    return None


def _hint_yaml(map_path: Path) -> None:
    """A plain image that a map_server YAML beside it names: say that the YAML has its origin and resolution."""
    if map_path.suffix.lower() not in IMAGE_SUFFIXES:
        return
    from ..io.ros import image_path

    for y in sorted(map_path.parent.glob("*.y*ml"))[:20]:
        try:
            if image_path(y).resolve() == map_path.resolve():
                log.warning("%s is the image of %s: plan the YAML for the map's origin and resolution "
                            "(the image alone has origin (0, 0))", map_path.name, y.name)
                return
        except (InputError, OSError):
            continue


def _inputs(map_path: Path) -> tuple[str, ...]:
    """The files a plan reads: the map and, for a ROS map, the image its YAML names."""
    files = [str(map_path)]
    if map_path.suffix.lower() in (".yaml", ".yml"):
        from ..io.ros import image_path

        try:
            files.append(str(image_path(map_path)))
        except InputError:
            pass  # load_map reports the bad YAML
    return tuple(files)


def _xy(p: list[float]) -> str:
    return f"({p[0]:g}, {p[1]:g})"


def format_summary(record: dict, grid: OccupancyGrid) -> str:
    """The human summary ``plan`` prints: one line per stage."""
    lines = [f"map {grid.name}: {grid.cols}x{grid.rows} cells at {grid.resolution:g} m; "
             f"start {_xy(record['start'])} -> goal {_xy(record['goal'])}; "
             f"search {record.get('options', {}).get('algorithm', '?')}"]
    if not record["found"]:
        lines.append("no path exists")
        return "\n".join(lines)
    lines.append(f"{'stage':<10} {'length (m)':>11} {'turns':>6} {'turning (deg)':>14} {'time (ms)':>10}")
    for name in StageName.values():
        st = record.get(name)
        if not st:
            continue
        turning = st.get("turning_angle")
        turning = f"{turning * 57.29577951308232:14.1f}" if turning is not None else f"{'-':>14}"
        lines.append(f"{name:<10} {st['length']:11.3f} {st['inflection_points']:6d} {turning} {st['time_s'] * 1e3:10.2f}")
    red = record.get("reduction")
    if red:
        def change(pct):
            return "n/a" if pct is None else f"{-pct:+.1f} %"

        lines.append(
            f"improved vs A*: length {change(red.get('length_pct'))}, "
            f"inflection points {change(red.get('inflection_points_pct'))}"
        )
    best = (record.get(StageName.SHORTEST.value) or {}).get("length")
    if best:
        over = [f"{name} {100.0 * (record[name]['length'] / best - 1.0):+.2f} %"
                for name in StageName.values() if name != StageName.SHORTEST.value and record.get(name)]
        lines.append("length over the exact optimum: " + ", ".join(over))
    return "\n".join(lines)
