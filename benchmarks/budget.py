#!/usr/bin/env python3
"""
benchmarks/budget.py
--------------------

Time budgets kept (issue 10, item 4): ``ImprovedAStar.solve(t)`` on a large map
where the whole pipeline needs much longer than ``t``. Prints per budget the
wall time of ``solve()`` (median and max over ``--repeat`` runs), the overrun
(wall time - budget), the status, the stage the termination condition stopped
and the stage returned; the first line is the unlimited solve (what the full
pipeline costs). Each budget runs two ways: ``ss.solve(t)`` (OMPL's
SimpleSetup hands the planner a termination condition object: the deadline
is unknown, the planner polls it) and ``planner.solve(t)`` (a number of
seconds: the deadline is known and the compiled stages keep it themselves).

    python benchmarks/budget.py [--map maze512-1-0] [--budgets 0.05 0.1 0.2] [--repeat 5]
                                [--raster]

Problem: the longest problem of the map's scenario file, the map given as
``grid=`` and an exact grid point check as the validity checker (OMPL's
DiscreteMotionValidator between states); ``--raster``: no grid, a pixel
lookup as si's only checker, rasterised at 1 cell (every segment of the
improvement stages is then checked through si: the full pipeline needs ~18 s
on maze512).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.geometric.planners import ImprovedAStar
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io.scenarios import read_scenarios

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"


def setup(name: str, raster: bool = False):
    grid = OccupancyGrid.from_movingai(DATA / f"{name}.map")
    longest = max(read_scenarios(DATA / f"{name}.map.scen"), key=lambda s: (s.optimal_length, s.index))
    space = ob.RealVectorStateSpace(2)
    b = ob.RealVectorBounds(2)
    b.low = [float(v) for v in grid.bounds[0]]
    b.high = [float(v) for v in grid.bounds[1]]
    space.setBounds(b)
    ss = og.SimpleSetup(space)
    if raster:
        free, res = ~grid.occupied, grid.resolution
        h, w = free.shape
        ox, oy = (float(v) for v in grid.origin)

        def lookup(s) -> bool:
            c, r = int((s[0] - ox) / res), int((s[1] - oy) / res)
            return 0 <= c < w and 0 <= r < h and bool(free[r, c])

        ss.setStateValidityChecker(lookup)
    else:
        chk = GridSegmentChecker(grid)
        ss.setStateValidityChecker(lambda s: chk.point_free((s[0], s[1])))
    s, g = space.allocState(), space.allocState()
    (s[0], s[1]), (g[0], g[1]) = grid.cell_to_world(longest.start), grid.cell_to_world(longest.goal)
    ss.setStartAndGoalStates(s, g)
    if raster:
        planner = ImprovedAStar(ss.getSpaceInformation())
        planner.setResolution(grid.resolution)
    else:
        planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    ss.setPlanner(planner)
    ss.setup()
    return ss, planner


def run(ss, planner, budget: float, via_ss: bool = False):
    ss.getProblemDefinition().clearSolutionPaths()
    t0 = time.perf_counter()
    status = ss.solve(budget) if via_ss else planner.solve(budget)
    dt = time.perf_counter() - t0
    m = planner.last_run_metrics
    return dt, status.name if hasattr(status, "name") else str(status), m.get("stopped_stage"), m.get("final_stage"), m


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[1])
    ap.add_argument("--map", default="maze512-1-0")
    ap.add_argument("--budgets", type=float, nargs="+", default=[0.05, 0.1, 0.2])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--raster", action="store_true", help="no grid: rasterise a pixel lookup (slow stages)")
    args = ap.parse_args(argv)
    ou.setLogLevel(ou.LOG_WARN)
    ss, planner = setup(args.map, args.raster)
    run(ss, planner, 0.05)  # warm-up: per-grid caches, first-call costs
    full = run(ss, planner, 600.0)
    m = full[4]
    print(f"{args.map}, longest problem: full solve {full[0]:.3f} s (search {m.get('astar_time_s', 0):.3f} s, "
          f"improve {m.get('improve_time_s', 0):.3f} s, validate {m.get('validate_time_s', 0):.3f} s), "
          f"final stage {full[3]}")
    print()
    print("| budget (s) | via | runs | median wall (s) | max wall (s) | median overrun (ms) | max overrun (ms) "
          "| status | stopped stage | returned stage |")
    print("|--:|---|--:|--:|--:|--:|--:|---|---|---|")
    for budget in args.budgets:
        for via_ss in (True, False):
            rows = [run(ss, planner, budget, via_ss) for _ in range(args.repeat)]
            walls = [r[0] for r in rows]
            statuses = sorted({str(r[1]) for r in rows})
            stopped = sorted({str(r[2]) for r in rows})
            final = sorted({str(r[3]) for r in rows})
            via = "ss.solve (ptc)" if via_ss else "planner.solve (seconds)"
            print(f"| {budget:g} | {via} | {len(rows)} | {statistics.median(walls):.3f} | {max(walls):.3f} | "
                  f"{1e3 * (statistics.median(walls) - budget):+.1f} | {1e3 * (max(walls) - budget):+.1f} | "
                  f"{', '.join(statuses)} | {', '.join(stopped)} | {', '.join(final)} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
