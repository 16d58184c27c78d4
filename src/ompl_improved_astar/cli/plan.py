"""
plan.py
-------

``ompl-improved-astar plan MAP --start X Y --goal X Y``: A*, improved A* and
the smoothed path on one map, as a human summary or one JSON object.
"""

from __future__ import annotations

import argparse
import json
import sys

from .._checks import positive
from ..errors import QueryError
from ..grid import OccupancyGrid
from ..io import load_map
from . import EXIT_NO_PATH, EXIT_OK
from ._options import (
    add_planning_options,
    check_output_file,
    check_planning_options,
    make_checker,
    planning_kwargs,
)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "plan",
        help="plan a path on a map (A*, improved A*, smoothed)",
        description="Plan between two points of a map with A*, then bisection + two-way pruning "
        "(improved A*) and cubic B-spline smoothing. Maps: ROS map_server .yaml, Moving AI .map, "
        ".png/.pgm images.",
    )
    p.add_argument("map", help="map file (.yaml, .map, .png, .pgm)")
    p.add_argument("--start", nargs=2, type=float, required=True, metavar=("X", "Y"), help="start, world metres")
    p.add_argument("--goal", nargs=2, type=float, required=True, metavar=("X", "Y"), help="goal, world metres")
    p.add_argument("--cells", action="store_true", help="read --start/--goal as (col, row) cells; plan between cell centres")
    p.add_argument("--resolution", type=float, default=None, help="metres per cell for image maps (default 1)")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    p.add_argument("--plot", metavar="FILE.png", help="draw the map and the paths into a PNG file")
    add_planning_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..pipeline import plan

    check_planning_options(args)
    if args.resolution is not None:
        positive(args.resolution, "--resolution")
    plot_path = check_output_file(args.plot, "--plot", (".png",), inputs=(args.map,)) if args.plot else None
    raw = load_map(args.map, args.resolution)
    grid = raw.inflate(args.radius)
    checker = make_checker(args, grid, raw)
    try:
        result = plan(grid, args.start, args.goal, cells=args.cells, checker=checker, **planning_kwargs(args))
    except QueryError as exc:
        if args.radius > 0:  # say why a free-looking cell is "occupied"
            raise QueryError(f"{exc} (obstacles inflated by --radius {args.radius:g} m)") from None
        raise
    record = result.to_dict()
    if plot_path is not None:
        from ..plot import plot_plan

        title = raw.name + (f" (robot radius {args.radius:g} m)" if args.radius > 0 else "")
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


def _xy(p: list[float]) -> str:
    return f"({p[0]:g}, {p[1]:g})"


def format_summary(record: dict, grid: OccupancyGrid) -> str:
    """The human summary ``plan`` prints: one line per stage."""
    lines = [f"map {grid.name}: {grid.cols}x{grid.rows} cells at {grid.resolution:g} m; "
             f"start {_xy(record['start'])} -> goal {_xy(record['goal'])}"]
    if not record["found"]:
        lines.append("no path exists")
        return "\n".join(lines)
    lines.append(f"{'stage':<10} {'length (m)':>11} {'turns':>6} {'turning (deg)':>14} {'time (ms)':>10}")
    for name in ("astar", "improved", "smoothed"):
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
    return "\n".join(lines)
