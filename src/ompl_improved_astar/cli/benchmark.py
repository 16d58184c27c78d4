"""
``ompl-improved-astar benchmark``: run planners with ``ompl.tools.Benchmark``
on maps and write OMPL logs, ``benchmark.db`` (Planner Arena), figures and a
summary table (printed as Markdown and saved as ``summary.md``).
"""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError

DEFAULT_PLANNERS = "ImprovedAStar,AStar,RRTstar,PRM"


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "benchmark",
        help="compare planners with ompl.tools.Benchmark (log, SQLite db, plots, table)",
        description=(
            "Benchmark planners with ompl.tools.Benchmark. MAP is a map file (.map, .yaml, "
            ".png), a bundled map name (paper40), or a Moving AI scenario selection "
            "FILE.map.scen:0,10 "
            "(or FILE.map:0,10 with the .scen beside it; FILE.scen alone = its last problem). "
            "Writes one OMPL log per problem, benchmark.db (ompl_benchmark_statistics format, "
            "loadable by Planner Arena), box-plot and path PNGs and summary.md into --out, and "
            "prints the summary table."
        ),
    )
    p.add_argument(
        "maps", nargs="+", metavar="MAP", help="map file, bundled name or FILE.scen:INDICES"
    )
    p.add_argument(
        "--planners",
        default=DEFAULT_PLANNERS,
        help=f"comma-separated planner names (default {DEFAULT_PLANNERS}); "
        "ImprovedAStar, AStar or any ompl.geometric planner (RRTstar, PRM, RRTConnect, BITstar...)",
    )
    p.add_argument("--runs", type=int, default=10, help="runs per planner and problem (default 10)")
    p.add_argument(
        "--time", type=float, default=1.0, help="time budget per run, seconds (default 1)"
    )
    p.add_argument("--out", default="benchmark", help="output folder (default ./benchmark)")
    p.add_argument("--jobs", type=int, default=1, help="parallel worker processes (default 1)")
    p.add_argument(
        "--motion-validator",
        choices=("exact", "discrete"),
        default="exact",
        help="motion checks of sampling planners: exact segment check (default) or "
        "OMPL's DiscreteMotionValidator (may clip obstacle corners)",
    )
    p.add_argument(
        "--collision",
        choices=("grid", "fcl"),
        default="grid",
        help="collision backend of the world: exact grid line of sight on the inflated grid "
        "(default) or the FCL swept disc of --radius",
    )
    p.add_argument("--radius", type=float, default=0.0, help="robot radius, metres (default 0)")
    p.add_argument(
        "--start",
        nargs=2,
        type=float,
        metavar=("X", "Y"),
        help="start, world metres, for maps given without a scenario selection",
    )
    p.add_argument(
        "--goal",
        nargs=2,
        type=float,
        metavar=("X", "Y"),
        help="goal, world metres, for maps given without a scenario selection",
    )
    p.add_argument(
        "--no-simplify", action="store_true", help="skip OMPL's and our path simplifiers"
    )
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    from ..tools.benchmark import run_campaign

    if (args.start is None) != (args.goal is None):
        raise InputError("give both --start and --goal, or neither")
    result = run_campaign(
        args.maps,
        args.planners,
        runs=args.runs,
        time=args.time,
        out=args.out,
        jobs=args.jobs,
        motion_validator=args.motion_validator,
        collision=args.collision,
        simplify=not args.no_simplify,
        radius=args.radius,
        start=args.start,
        goal=args.goal,
        plots=not args.no_plots,
        progress=not args.no_progress,
    )
    sys.stdout.write(result.summary_path.read_text())
    print(
        f"\nwrote {len(result.logs)} OMPL log(s), {result.database}, "
        f"{len(result.figures)} figure(s) and {result.summary_path}",
        file=sys.stderr,
    )
    return 0
