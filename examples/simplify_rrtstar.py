#!/usr/bin/env python3
"""
Post-process an RRT* (or PRM) path with the improved A*'s PathSimplifier.

OMPL plans on a bundled grid map with its default DiscreteMotionValidator;
the raw path, OMPL's own simplifier (``simplifyMax``) and ours (repair,
bisection + two-way pruning, B-spline; exact grid line of sight) are compared
on length, inflection points and the *exact* collision check, which OMPL's
sampled motion check does not guarantee.

    python examples/simplify_rrtstar.py
    python examples/simplify_rrtstar.py --planner PRM --seed 7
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
from ompl_improved_astar.geometric.path_simplifier import PathSimplifier
from ompl_improved_astar.geometric.paths import path_to_array
from ompl_improved_astar.io import default_query
from ompl_improved_astar.metrics import inflection_points, path_length

DEFAULT_MAP = Path(__file__).resolve().parents[1] / "maps" / "paper40.map"


def make_setup(grid, start, goal):
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.low = [float(v) for v in grid.bounds[0]]
    bounds.high = [float(v) for v in grid.bounds[1]]
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    checker = GridSegmentChecker(grid)
    ss.setStateValidityChecker(lambda s: checker.point_free((s[0], s[1])))
    s, g = space.allocState(), space.allocState()
    s[0], s[1] = map(float, start)
    g[0], g[1] = map(float, goal)
    ss.setStartAndGoalStates(s, g)
    return ss


def describe(label, path, exact):
    pts = path_to_array(path)[:, :2]
    free = exact.many(pts[:-1], pts[1:])
    curve = path.getStateCount() > 60  # a sampled B-spline: count turns, not samples
    print(
        f"{label:<22} length {path_length(pts):8.3f} m  "
        f"inflection {inflection_points(pts, curve=curve):3d}  "
        f"states {path.getStateCount():5d}  OMPL check {str(path.check()):5}  "
        f"exact {'free' if free.all() else f'{np.count_nonzero(~free)} colliding segment(s)'}"
    )
    return bool(free.all())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", type=Path, default=DEFAULT_MAP)
    parser.add_argument("--planner", choices=["RRTstar", "PRM"], default="RRTstar")
    parser.add_argument("--time", type=float, default=1.0, help="planning time, seconds")
    parser.add_argument("--seed", type=int, default=1, help="OMPL random seed")
    args = parser.parse_args(argv)

    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(args.seed)
    try:
        grid = load_map(args.map)
    except ImprovedAStarError as exc:  # a missing or malformed map: one line, exit code 2
        parser.error(str(exc))
    try:
        start, goal = default_query(grid)  # the library's one default-query rule
    except ImprovedAStarError as exc:
        raise SystemExit(str(exc)) from None
    ss = make_setup(grid, start, goal)
    si = ss.getSpaceInformation()
    ss.setPlanner(og.RRTstar(si) if args.planner == "RRTstar" else og.PRM(si))
    status = ss.solve(args.time)
    print(f"map {grid!r}, {args.planner} for {args.time:g} s: {status.getStatus().name}")
    if not ss.haveExactSolutionPath():
        return 1
    exact = GridSegmentChecker(grid)
    raw = ss.getSolutionPath()
    ompl_path = og.PathGeometric(raw)
    ours = og.PathGeometric(raw)
    describe(f"{args.planner}", raw, exact)
    og.PathSimplifier(si).simplifyMax(ompl_path)
    describe("+ OMPL simplifyMax", ompl_path, exact)
    ps = PathSimplifier(si, grid)  # exact line of sight on the map (and si's own checks)
    valid = ps.simplify(ours)
    ok = describe("+ PathSimplifier", ours, exact)
    print(
        f"PathSimplifier.simplify -> {valid}; "
        f"steps kept {ps.stats['kept']}, rejected {ps.stats['rejected']}"
    )
    return 0 if (valid and ok) else 1


if __name__ == "__main__":
    sys.exit(main())
