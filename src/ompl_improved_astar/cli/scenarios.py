"""
scenarios.py
------------

``ompl-improved-astar scenarios MAP.map.scen``: run the problems of a Moving
AI scenario file (the map it names is read from beside the ``.scen``), one
JSON object per problem in file order, then a summary line. ``--shortest``
adds each problem's exact any-angle optimum (the stage ``shortest``) and the
mean length of the other stages over it to the summary.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Any

from ..errors import InputError, MapFormatError
from ..grid import OccupancyGrid
from ..io.scenarios import Scenario
from ..typed import StageName
from . import EXIT_OK
from ._options import (
    add_planning_options,
    check_output_file,
    check_planning_options,
    clearance_checker,
    make_checker,
    planning_kwargs,
)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "scenarios",
        help="run the problems of a Moving AI .scen file",
        description="Run every problem (or the first N) of a Moving AI scenario file through A*, "
        "improved A* and smoothing; JSON lines out, with each problem's optimal_length.",
    )
    p.add_argument("scen", help="Moving AI scenario file (.scen); its map is looked up beside it")
    p.add_argument("--limit", type=int, default=None, metavar="N", help="run only the first N problems")
    p.add_argument("--every", type=int, default=1, metavar="K", help="run every K-th problem (default 1: all)")
    p.add_argument("--jsonl", metavar="FILE", help="write the JSON lines to FILE (default: stdout)")
    add_planning_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the ``scenarios`` subcommand; the exit code."""
    from tqdm import tqdm

    from ..io import load_movingai, read_scenarios, scenario_map_path
    from ..pipeline import no_path_result, plan

    check_planning_options(args)
    if args.limit is not None and args.limit < 1:
        raise InputError(f"--limit must be >= 1, got {args.limit}")
    if args.every < 1:
        raise InputError(f"--every must be >= 1, got {args.every}")
    out_path = check_output_file(args.jsonl, "--jsonl", inputs=(args.scen,)) if args.jsonl else None
    problems = read_scenarios(args.scen)
    if not problems:
        raise MapFormatError(f"{args.scen}: no problems in the scenario file")
    names = {s.map_name for s in problems}
    if len(names) > 1:
        raise MapFormatError(f"{args.scen}: problems name several maps ({', '.join(sorted(names))}); expected one")
    map_path = scenario_map_path(args.scen, problems[0])
    if out_path is not None:  # nor the map the scenario names
        check_output_file(args.jsonl, "--jsonl", inputs=(args.scen, str(map_path)))
    raw = load_movingai(map_path)
    if (raw.cols, raw.rows) != (problems[0].width, problems[0].height):
        raise MapFormatError(
            f"{args.scen}: problems are for a {problems[0].width}x{problems[0].height} map, "
            f"but {map_path} is {raw.cols}x{raw.rows}"
        )
    grid = raw.inflate(args.radius)
    checker = make_checker(args, grid, raw)
    measure = clearance_checker(args, raw, checker)
    selected = problems[:: args.every]
    if args.limit is not None:
        selected = selected[: args.limit]
    kwargs = planning_kwargs(args)

    tmp = out_path.with_name(f".{out_path.name}.tmp") if out_path else None
    stats: dict[str, Any] = dict(found=0, max_err=0.0, len_red=[], inf_red=[], colliding=0, skipped=0,
                                 over={name: [] for name in StageName.values() if name != StageName.SHORTEST.value})
    t0 = time.perf_counter()
    sink = sys.stdout
    try:
        if tmp:
            sink = open(tmp, "w")
        for s in tqdm(selected, desc=os.path.basename(args.scen), unit="problem", file=sys.stderr,
                      disable=None, leave=False):
            skipped = _blocked_by_radius(raw, grid, s, args.radius)
            if skipped:
                stats["skipped"] += 1
                result = no_path_result(grid, grid.cell_to_world(s.start), grid.cell_to_world(s.goal), kwargs)
            else:
                result = plan(grid, s.start, s.goal, cells=True, checker=checker, clearance_checker=measure,
                              radius=args.radius, **kwargs)
            rec = result.to_dict()
            if skipped:
                rec["skipped"] = skipped
            rec["index"] = s.index
            rec["bucket"] = s.bucket
            rec["optimal_length"] = s.optimal_length
            sink.write(json.dumps(rec) + "\n")
            if result.found:
                stats["found"] += 1
                if not all(st.extras.get("collision_free", True) for st in result.stages.values()):
                    stats["colliding"] += 1
                if args.radius == 0 and args.connectivity == 8 and not args.corner_cutting:
                    cost = rec["astar"].get("cost", rec["astar"]["length"])
                    stats["max_err"] = max(stats["max_err"], abs(cost - s.optimal_length))
                red = rec.get("reduction") or {}
                if red.get("length_pct") is not None:
                    stats["len_red"].append(red["length_pct"])
                if red.get("inflection_points_pct") is not None:
                    stats["inf_red"].append(red["inflection_points_pct"])
                best = rec.get(StageName.SHORTEST.value, {}).get("length")
                for name, over in stats["over"].items():
                    if best and name in rec:
                        over.append(100.0 * (rec[name]["length"] / best - 1.0))
        if tmp is not None and out_path is not None:
            sink.close()
            os.replace(tmp, out_path)
    except BaseException as exc:
        if tmp:
            if sink is not sys.stdout:
                sink.close()
            tmp.unlink(missing_ok=True)
        if tmp and isinstance(exc, OSError):
            raise InputError(f"--jsonl {str(out_path)!r}: cannot write ({exc.strerror or exc})") from None
        raise
    elapsed = time.perf_counter() - t0

    def mean(v: list[float]) -> str:
        return f"{sum(v) / len(v):.2f} %" if v else "n/a"

    summary = (
        f"{os.path.basename(args.scen)}: {len(selected)} problems, {stats['found']} paths found"
        + (f", {stats['skipped']} skipped (start or goal within --radius of an obstacle)" if stats["skipped"] else "")
        + (f", max |A* - optimal| {stats['max_err']:.2e}" if stats["found"] and args.radius == 0 and args.connectivity == 8 and not args.corner_cutting else "")
        + f", mean reduction improved vs A*: length {mean(stats['len_red'])}, "
        f"inflection points {mean(stats['inf_red'])}, "
        + ("mean length over the exact optimum: "
           + ", ".join(f"{name} {sum(v) / len(v):+.2f} %" for name, v in stats["over"].items() if v) + ", "
           if args.shortest and stats["found"] else "")
        + f"{stats['found'] - stats['colliding']}/{stats['found']} collision-free, {elapsed:.2f} s"
    )
    print(summary, file=sys.stderr if out_path is None else sys.stdout)
    return EXIT_OK


def _blocked_by_radius(raw: OccupancyGrid, grid: OccupancyGrid, problem: Scenario, radius: float) -> str | None:
    """
    Why a problem cannot be planned for a robot of ``radius`` (None: it can).

    Its start or goal is free on the map but inside the robot-radius
    inflation: the problem is infeasible for this robot, not bad input (a
    start or goal blocked on the map itself still raises).
    """
    if radius <= 0:
        return None
    for what, cell in (("start", problem.start), ("goal", problem.goal)):
        raw.check_cell(cell, what)
        if grid.cell_is_occupied(cell):
            return f"{what} cell (col {cell[0]}, row {cell[1]}) is within the robot radius {radius:g} m of an obstacle"
    return None
