#!/usr/bin/env python3
"""
Plan on a bundled occupancy-grid map with OMPL's SimpleSetup and ImprovedAStar.

The map becomes an R^2 (or SE2) planning problem whose state validity checker
and motion validator are the exact FCL ones of validity.py (``--validator
grid`` uses a plain grid point check and OMPL's default discrete motion
validator instead); ``ImprovedAStar`` is set as the planner like any OMPL
planner, and the solution path is checked and measured.

    python examples/plan_bundled_map.py                       # maps/paper40.map
    python examples/plan_bundled_map.py --planner AStar
    python examples/plan_bundled_map.py --map ../shared/data/movingai/arena.map --se2
"""

# Author: ompl-improved-astar developers

import argparse
import sys
from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from ompl_improved_astar import GridSegmentChecker, ImprovedAStarError, load_map
from ompl_improved_astar.base.motion_validators import FclMotionValidator
from ompl_improved_astar.base.validity import FclStateValidityChecker
from ompl_improved_astar.fcl import FclWorld
from ompl_improved_astar.geometric.paths import path_to_array
from ompl_improved_astar.geometric.planners import AStar, ImprovedAStar
from ompl_improved_astar.io import default_query
from ompl_improved_astar.metrics import inflection_points, path_length

DEFAULT_MAP = Path(__file__).resolve().parents[1] / "maps" / "paper40.map"


def make_setup(grid, start, goal, se2, world=None):
    space = ob.SE2StateSpace() if se2 else ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.low = [float(v) for v in grid.bounds[0]]
    bounds.high = [float(v) for v in grid.bounds[1]]
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    checker = GridSegmentChecker(grid)
    if world is not None:
        si = ss.getSpaceInformation()
        # OMPL's shared_ptr keeps these Python objects alive as long as it holds them
        ss.setStateValidityChecker(FclStateValidityChecker(si, world))
        si.setMotionValidator(FclMotionValidator(si, world))
    elif se2:
        ss.setStateValidityChecker(lambda s: checker.point_free((s.getX(), s.getY())))
    else:
        ss.setStateValidityChecker(lambda s: checker.point_free((s[0], s[1])))
    s, g = space.allocState(), space.allocState()
    if se2:
        s.setXY(*map(float, start))
        g.setXY(*map(float, goal))
    else:
        s[0], s[1] = map(float, start)
        g[0], g[1] = map(float, goal)
    ss.setStartAndGoalStates(s, g)
    return ss


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--map", type=Path, default=DEFAULT_MAP, help="map file (Moving AI .map, ROS .yaml, image)"
    )
    parser.add_argument("--planner", choices=["ImprovedAStar", "AStar"], default="ImprovedAStar")
    parser.add_argument(
        "--start", type=float, nargs=2, metavar=("X", "Y"), help="metres (default: a free corner)"
    )
    parser.add_argument(
        "--goal", type=float, nargs=2, metavar=("X", "Y"), help="metres (default: the far corner)"
    )
    parser.add_argument("--se2", action="store_true", help="plan in SE2 (heading along the path)")
    parser.add_argument(
        "--rasterise",
        action="store_true",
        help="do not pass the grid: let the planner rasterise the validity checker",
    )
    parser.add_argument(
        "--validator",
        choices=["fcl", "grid"],
        default="fcl",
        help="exact FCL validity checker + motion validator, or grid point check + "
        "OMPL's DiscreteMotionValidator",
    )
    parser.add_argument("--time", type=float, default=5.0, help="planning time budget, seconds")
    args = parser.parse_args(argv)

    ou.setLogLevel(ou.LOG_WARN)
    try:
        grid = load_map(args.map)
    except ImprovedAStarError as exc:  # a missing or malformed map: one line, exit code 2
        parser.error(str(exc))
    try:
        start, goal = default_query(grid)  # the library's one default-query rule
    except ImprovedAStarError as exc:
        raise SystemExit(str(exc)) from None
    start = np.array(args.start) if args.start else np.asarray(start)
    goal = np.array(args.goal) if args.goal else np.asarray(goal)

    world = FclWorld.from_grid(grid) if args.validator == "fcl" else None
    ss = make_setup(grid, start, goal, args.se2, world)
    si = ss.getSpaceInformation()
    cls = ImprovedAStar if args.planner == "ImprovedAStar" else AStar
    planner = cls(si) if args.rasterise else cls(si, grid=grid, world=world)
    ss.setPlanner(planner)
    status = ss.solve(args.time)

    print(f"map        {grid!r}")
    print(f"query      ({start[0]:g}, {start[1]:g}) -> ({goal[0]:g}, {goal[1]:g})")
    print(
        f"validator  {type(si.getStateValidityChecker()).__name__}, "
        f"{'FclMotionValidator' if world is not None else 'DiscreteMotionValidator'}"
    )
    print(f"planner    {planner.getName()}  params {planner.get_params()}")
    print(f"status     {status.getStatus().name}")
    if not ss.haveExactSolutionPath():
        return 1
    path = ss.getSolutionPath()
    pts = path_to_array(path)[:, :2]
    m = planner.last_run_metrics
    curve = m.get("final_stage") == "smoothed"
    print(
        f"time       {m['time_s'] * 1e3:.1f} ms (A* {m['astar_time_s'] * 1e3:.1f} ms, "
        f"{m['expansions']} expansions)"
    )
    print(f"length     {path_length(pts):.3f} m (A* {m['astar_length']:.3f} m)")
    print(f"inflection {inflection_points(pts, curve=curve)} (A* {m['astar_inflection_points']})")
    print(
        f"states     {path.getStateCount()}  final stage {m['final_stage']}  valid {path.check()}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
