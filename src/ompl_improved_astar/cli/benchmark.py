"""
``ompl-improved-astar benchmark``: run planners with ``ompl.tools.Benchmark``
on maps and write OMPL logs, ``benchmark.db`` (Planner Arena), figures and a
summary table (printed as Markdown and saved as ``summary.md``).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from typing import Any

from ..errors import InputError
from ..tools.benchmark.inputs import OUR_PLANNERS

DEFAULT_PLANNERS = "ImprovedAStar,AStar,RRTstar,PRM"


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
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
            "prints the summary table. Every finished run is appended to DIR/journal.jsonl at once: "
            "an interrupted campaign (Ctrl-C, SIGTERM) keeps its runs and continues with --resume; "
            "--rebuild DIR writes the outputs again from the journal. --jobs N > 1 runs on a local "
            "Dask cluster of N worker processes, --scheduler ADDRESS on a running Dask cluster "
            '(both need the cluster extra: pip install ".[cluster]").'
        ),
    )
    p.add_argument(
        "maps", nargs="*", metavar="MAP", help="map file, bundled name or FILE.scen:INDICES"
    )
    p.add_argument(
        "--planners",
        default=DEFAULT_PLANNERS,
        help=f"comma-separated planner names (default {DEFAULT_PLANNERS}); "
        f"{', '.join(OUR_PLANNERS)} or any ompl.geometric planner (RRTstar, PRM, RRTConnect, BITstar...)",
    )
    p.add_argument("--runs", type=int, default=10, help="runs per planner and problem (default 10)")
    p.add_argument(
        "--time", type=float, default=1.0, help="time budget per run, seconds (default 1)"
    )
    p.add_argument("--out", default="benchmark", help="output folder (default ./benchmark)")
    p.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="worker processes (default 1: every run in this process; N > 1: a local Dask "
        "cluster of N single-threaded workers)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the workers of a running Dask scheduler, e.g. tcp://host:8786 "
        "(start it with `dask scheduler`, workers with `dask worker ADDRESS --nthreads 1`)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the campaign journaled in --out: run only the units not in its journal "
        "(the same maps, planners, budget and options are required)",
    )
    p.add_argument(
        "--seed",
        type=int,
        metavar="S",
        help="run every unit in a fresh process with OMPL random seed S+i (unit i in campaign "
        "order), so any run can be repeated alone; slower (a process start per unit)",
    )
    p.add_argument(
        "--rebuild",
        metavar="DIR",
        help="write the logs, benchmark.db, summary.md, paths.json and figures of DIR again "
        "from its journal, running nothing (no MAP needed)",
    )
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


def resume_command(args: argparse.Namespace) -> str:
    """The command line that resumes the campaign ``args`` describe."""
    words = ["ompl-improved-astar", "benchmark", *args.maps]
    words += ["--planners", args.planners, "--runs", str(args.runs), "--time", repr(args.time)]
    words += ["--out", args.out]
    if args.scheduler:
        words += ["--scheduler", args.scheduler]
    elif args.jobs != 1:
        words += ["--jobs", str(args.jobs)]
    if args.motion_validator != "exact":
        words += ["--motion-validator", args.motion_validator]
    if args.collision != "grid":
        words += ["--collision", args.collision]
    if args.radius:
        words += ["--radius", repr(args.radius)]
    if args.seed is not None:
        words += ["--seed", str(args.seed)]
    if args.start is not None:
        words += ["--start", *map(repr, args.start), "--goal", *map(repr, args.goal)]
    for flag in ("no_simplify", "no_plots", "no_progress"):
        if getattr(args, flag):
            words.append("--" + flag.replace("_", "-"))
    words.append("--resume")
    return shlex.join(words)


def run(args: argparse.Namespace) -> int:
    from ..tools.benchmark import CampaignInterrupted, rebuild, run_campaign, summary_markdown

    if args.rebuild is not None:
        if args.maps:
            raise InputError("--rebuild DIR takes no MAP arguments")
        result = rebuild(args.rebuild, plots=not args.no_plots)
        sys.stdout.write(summary_markdown(result.summary))
        print(
            f"\nrebuilt {len(result.logs)} OMPL log(s), {result.database}, "
            f"{len(result.figures)} figure(s) and {result.summary_path} from "
            f"{result.done} journaled run(s) of {result.total}",
            file=sys.stderr,
        )
        return 0
    if not args.maps:
        raise InputError("give at least one MAP (or --rebuild DIR)")
    if (args.start is None) != (args.goal is None):
        raise InputError("give both --start and --goal, or neither")
    try:
        result = run_campaign(
            args.maps,
            args.planners,
            runs=args.runs,
            time=args.time,
            out=args.out,
            jobs=args.jobs,
            scheduler=args.scheduler,
            resume=args.resume,
            seed=args.seed,
            motion_validator=args.motion_validator,
            collision=args.collision,
            simplify=not args.no_simplify,
            radius=args.radius,
            start=args.start,
            goal=args.goal,
            plots=not args.no_plots,
            progress=not args.no_progress,
        )
    except CampaignInterrupted as exc:
        r = exc.result
        print(
            f"interrupted: {r.done} of {r.total} runs done; wrote the outputs for them into "
            f"{r.out}\nresume with: {resume_command(args)}",
            file=sys.stderr,
        )
        return 128 + exc.signum
    sys.stdout.write(summary_markdown(result.summary))
    crashed = f", {result.crashed} crashed run(s)" if result.crashed else ""
    print(
        f"\nwrote {len(result.logs)} OMPL log(s), {result.database}, "
        f"{len(result.figures)} figure(s) and {result.summary_path}{crashed}",
        file=sys.stderr,
    )
    return 0
