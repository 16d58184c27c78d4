#!/usr/bin/env python3
"""
benchmarks/planners.py
----------------------

Measurements for docs/planners.md:

* ``penetration``: how deep RRT* / PRM paths cut into grid obstacles when OMPL's
  default ``DiscreteMotionValidator`` checks motions at the default
  resolution (1 % of the space extent), versus the exact
  ``FclMotionValidator`` (base/motion_validators.py). Depth = the largest distance, in
  cells, from a point of the path inside an obstacle to the obstacle's
  boundary (shapely, from the grid's squares; independent of the checkers).
* ``table``: ImprovedAStar, AStar, RRTstar and PRM on the same problem with
  the same time budget; RRT* / PRM raw, after OMPL's ``simplifyMax`` and
  after our ``PathSimplifier`` (exact grid line of sight): time, length,
  inflection points, exactly collision-free runs.

* ``overhead``: the planner targets of issue 10, all in one process: the
  solve time of ``ImprovedAStar`` against ``AStar`` (same grid, same search)
  on paper40 (README set-up: ``grid=`` and ``world=``, FCL validity checker
  and motion validator; and ``grid=`` with a grid point check) and on a
  450x450 maze image (OMPL's maze demo: a pixel lookup as validity checker,
  1-px cells given as ``grid=``, and rasterised from the checker); then
  ``PathSimplifier(si, grid)`` and ``PathSimplifier(si)`` on RRTConnect paths
  of that maze against OMPL's ``simplifyMax`` on copies of the same paths.
  Median of ``--runs`` solves each; ratio = ours / baseline. The last columns split the
  solve time: the planners' ``validate_time_s`` (the final check against si) and
  ImprovedAStar's ``improve_time_s`` (pruning + B-spline, their metrics).

    python benchmarks/planners.py penetration --runs 20 --time 0.5 --fcl-time 2
    python benchmarks/planners.py table --runs 10 --time 1.0
    python benchmarks/planners.py overhead --runs 20 --paths 10 [--cpu]

Needs shapely (test-only dependency) for ``penetration``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from ompl_improved_astar.base.motion_validators import FclMotionValidator
from ompl_improved_astar.base.validity import FclStateValidityChecker
from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.fcl import FclWorld
from ompl_improved_astar.geometric.path_simplifier import PathSimplifier
from ompl_improved_astar.geometric.paths import path_to_array
from ompl_improved_astar.geometric.planners import AStar, ImprovedAStar
from ompl_improved_astar.io import load_map
from ompl_improved_astar.metrics import inflection_points, path_length
from ompl_improved_astar.search import astar

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_MAPS = [
    ROOT / "maps" / "paper40.map",
    ROOT.parent / "shared" / "data" / "movingai" / "arena.map",
]


# -- problem -------------------------------------------------------------------------------------


def corner_query(grid):
    """
    Free cells nearest the lower-left and the upper-right corner that A* connects.

    Kept (rather than ``io.bundled.default_query``): the figures in docs/planners.md were
    measured with this query (corners by row + column, not Euclidean distance).
    """
    free = np.argwhere(~grid.occupied)  # (row, col)
    start = free[np.argmin(free.sum(axis=1))]
    for goal in free[np.argsort(-free.sum(axis=1))]:
        if astar(grid, start[::-1], goal[::-1], cells=True).found:
            return grid.cell_to_world(start[::-1]), grid.cell_to_world(goal[::-1])
    raise SystemExit("no two connected free cells")


class Problem:
    """A SimpleSetup on a grid map with a chosen validator ("discrete" or "fcl")."""

    def __init__(self, grid, start, goal, validator: str):
        self.grid, self.start, self.goal = grid, start, goal
        space = ob.RealVectorStateSpace(2)
        b = ob.RealVectorBounds(2)
        b.low = [float(v) for v in grid.bounds[0]]
        b.high = [float(v) for v in grid.bounds[1]]
        space.setBounds(b)
        self.ss = og.SimpleSetup(space)
        self.si = self.ss.getSpaceInformation()
        if validator == "fcl":
            self.world = FclWorld.from_grid(grid)
            self._svc = FclStateValidityChecker(self.si, self.world)
            self._mv = FclMotionValidator(self.si, self.world)
            self.ss.setStateValidityChecker(self._svc)
            self.si.setMotionValidator(self._mv)
        else:  # exact point check, OMPL's default DiscreteMotionValidator between states
            chk = GridSegmentChecker(grid)
            self._fn = lambda s: chk.point_free((s[0], s[1]))
            self.ss.setStateValidityChecker(self._fn)
        s, g = space.allocState(), space.allocState()
        s[0], s[1] = map(float, start)
        g[0], g[1] = map(float, goal)
        self.ss.setStartAndGoalStates(s, g)

    def solve(self, planner, budget):
        self.ss.clear()
        self.ss.setPlanner(planner)
        self.ss.setup()
        t0 = time.perf_counter()
        status = self.ss.solve(budget)
        dt = time.perf_counter() - t0
        if not self.ss.haveExactSolutionPath():
            return None, dt, status
        return og.PathGeometric(self.ss.getSolutionPath()), dt, status


def make_planner(name, si, grid):
    return {
        "ImprovedAStar": lambda: ImprovedAStar(si, grid=grid),
        "AStar": lambda: AStar(si, grid=grid),
        "RRTstar": lambda: og.RRTstar(si),
        "PRM": lambda: og.PRM(si),
    }[name]()


# -- independent penetration depth ---------------------------------------------------------------


class Penetration:
    """Depth (cells) of a polyline inside the obstacles of a grid (plus the outside frame)."""

    def __init__(self, grid):
        import shapely
        from shapely.geometry import box
        from shapely.ops import unary_union

        self.shapely = shapely
        self.grid = grid
        occ = np.ones((grid.rows + 2, grid.cols + 2), dtype=bool)
        occ[1:-1, 1:-1] = grid.occupied
        self.union = unary_union(
            [box(c - 1, r - 1, c, r) for r, c in zip(*np.nonzero(occ), strict=True)]
        )
        self.boundary = self.union.boundary
        self.exact = GridSegmentChecker(grid)

    def depth(self, pts) -> float:
        from shapely.geometry import LineString

        u = self.grid.world_to_grid_units(np.asarray(pts)[:, :2])
        best = 0.0
        for a, b in zip(u[:-1], u[1:], strict=True):
            if np.array_equal(a, b):
                continue
            inter = LineString([a, b]).intersection(self.union)
            for piece in getattr(inter, "geoms", [inter]):
                if piece.is_empty or piece.length == 0.0:
                    continue
                t = np.linspace(0.0, piece.length, 257)
                samples = self.shapely.points([piece.interpolate(x).coords[0] for x in t])
                best = max(best, float(np.max(self.shapely.distance(samples, self.boundary))))
        return best

    def colliding_segments(self, pts) -> int:
        p = np.asarray(pts)[:, :2]
        return int(np.count_nonzero(~self.exact.many(p[:-1], p[1:])))


def run_penetration(args):
    print(
        "| map | planner | validator | runs solved | runs clipping (exact check) "
        "| max depth (cells) | "
        "median depth (cells) | after simplifyMax: clipping runs / max depth |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for map_path in args.maps:
        grid = load_map(map_path)
        start, goal = corner_query(grid)
        pen = Penetration(grid)
        for planner in ("RRTstar", "PRM"):
            for validator in ("discrete", "fcl"):
                depths, simp_depths, clipping, simp_clipping, solved = [], [], 0, 0, 0
                for _ in range(args.runs):
                    prob = Problem(grid, start, goal, validator)
                    budget = args.fcl_time if validator == "fcl" else args.time
                    path, _, _ = prob.solve(make_planner(planner, prob.si, grid), budget)
                    if path is None:
                        continue
                    solved += 1
                    pts = path_to_array(path)
                    depths.append(pen.depth(pts))
                    clipping += pen.colliding_segments(pts) > 0
                    og.PathSimplifier(prob.si).simplifyMax(path)
                    spts = path_to_array(path)
                    simp_depths.append(pen.depth(spts))
                    simp_clipping += pen.colliding_segments(spts) > 0
                name = Path(map_path).name
                res = prob.si.getStateValidityCheckingResolution()
                budget = args.fcl_time if validator == "fcl" else args.time
                vlabel = (
                    f"DiscreteMotionValidator (resolution {res:g})"
                    if validator == "discrete"
                    else "FclMotionValidator"
                ) + f", {budget:g} s"
                print(
                    f"| {name} | {planner} | {vlabel} | {solved}/{args.runs} | {clipping} | "
                    f"{max(depths, default=0):.3f} | "
                    f"{statistics.median(depths) if depths else 0:.3f} | "
                    f"{simp_clipping} / {max(simp_depths, default=0):.3f} |",
                    flush=True,
                )


# -- side-by-side table -------------------------------------------------------------------------


def summarise(rows):
    """Median time / length / inflection points and exactly-free count of a list of runs."""
    if not rows:
        return "–", "–", "–", "0"
    t = statistics.median(r[0] for r in rows)
    length = statistics.median(r[1] for r in rows)
    ip = statistics.median(r[2] for r in rows)
    free = sum(r[3] for r in rows)
    return f"{t * 1e3:.1f}", f"{length:.3f}", f"{ip:g}", f"{free}"


def measure(pts, exact, curve):
    p = np.asarray(pts)[:, :2]
    return (
        path_length(p),
        inflection_points(p, curve=curve),
        bool(np.all(exact.many(p[:-1], p[1:]))),
    )


def run_table(args):
    print(
        f"validator: {args.validator}; time budget {args.time:g} s per run; "
        f"{args.runs} runs for RRTstar/PRM, {args.grid_runs} for the grid planners; medians"
    )
    print()
    print(
        "| map | planner | solved | time (ms) | length (m) | inflection points "
        "| exactly free runs |"
    )
    print("|---|---|---|---|---|---|---|")
    for map_path in args.maps:
        grid = load_map(map_path)
        start, goal = corner_query(grid)
        name = Path(map_path).name
        exact = GridSegmentChecker(grid)
        for planner in ("ImprovedAStar", "AStar", "RRTstar", "PRM"):
            sampling = planner in ("RRTstar", "PRM")
            rows = (
                {"": [], " + OMPL simplifyMax": [], " + PathSimplifier": []}
                if sampling
                else {"": []}
            )
            solved = 0
            n = args.runs if sampling else args.grid_runs
            for _ in range(n):
                prob = Problem(grid, start, goal, args.validator)
                pl = make_planner(planner, prob.si, grid)
                path, dt, _ = prob.solve(pl, args.time)
                if path is None:
                    continue
                solved += 1
                curve = (not sampling) and getattr(pl, "last_run_metrics", {}).get(
                    "final_stage"
                ) == "smoothed"
                rows[""].append((dt, *measure(path_to_array(path), exact, curve)))
                if sampling:
                    ompl_path = og.PathGeometric(path)
                    t0 = time.perf_counter()
                    og.PathSimplifier(prob.si).simplifyMax(ompl_path)
                    t_ompl = time.perf_counter() - t0
                    rows[" + OMPL simplifyMax"].append(
                        (dt + t_ompl, *measure(path_to_array(ompl_path), exact, False))
                    )
                    ours = og.PathGeometric(path)
                    ps = PathSimplifier(prob.si, grid)
                    t0 = time.perf_counter()
                    ps.simplify(ours)
                    t_ours = time.perf_counter() - t0
                    smoothed = ours.getStateCount() > path.getStateCount() * 4
                    rows[" + PathSimplifier"].append(
                        (dt + t_ours, *measure(path_to_array(ours), exact, smoothed))
                    )
            for suffix, rs in rows.items():
                t, length, ip, free = summarise(rs)
                print(
                    f"| {name} | {planner}{suffix} | {solved}/{n} | {t} | {length} | {ip} "
                    f"| {free}/{len(rs)} |",
                    flush=True,
                )


# -- overheads: ImprovedAStar vs AStar, PathSimplifier vs simplifyMax -----------------------------


def maze_image(n: int = 9, cell: int = 50, wall: int = 10, seed: int = 3) -> np.ndarray:
    """A perfect maze image (True = free) of n x n rooms of ``cell`` px (OMPL's maze demo style)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from test_path_simplifier import perfect_maze

    return perfect_maze(n=n, cell=cell, wall=wall, seed=seed)


def pixel_setup(free: np.ndarray):
    """SimpleSetup whose only collision checking is a pixel lookup (OMPL's maze demo)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from test_path_simplifier import _pixel_setup

    return _pixel_setup(free)


def _grid_setup(grid, start, goal, validator):
    prob = Problem(grid, start, goal, validator)
    return prob.ss, getattr(prob, "world", None), prob


def _median_solve(ss, make, runs, budget):
    times = []
    planner = None
    for i in range(runs + 1):
        planner = make()
        ss.clear()
        ss.setPlanner(planner)
        ss.setup()
        t0 = time.perf_counter()
        ok = ss.solve(budget)
        dt = time.perf_counter() - t0
        if not ok or not ss.haveExactSolutionPath():
            raise SystemExit(f"{planner.getName()} found no exact path")
        if i:  # the first run warms the per-grid caches
            times.append(dt)
    return statistics.median(times), planner


def run_overhead(args):
    from ompl_improved_astar.grid import OccupancyGrid

    clock = "process CPU time (all threads)" if args.cpu else "wall time"
    if args.cpu:  # a loaded machine: wall times mostly measure the scheduler
        time.perf_counter = time.process_time
    print(f"median of {args.runs} solves ({clock}, one process, interleaved); ratio = ImprovedAStar / AStar")
    print()
    print("| problem | AStar (ms) | ImprovedAStar (ms) | ratio | ImprovedAStar final stage "
          "| AStar validation (ms) | ImprovedAStar stages / validation (ms) |")
    print("|---|--:|--:|--:|---|--:|--:|")
    paper = load_map(ROOT / "maps" / "paper40.map")
    cases = []
    for validator, label in (("fcl", "paper40, grid= + world=, FCL checkers"),
                             ("discrete", "paper40, grid=, grid point check")):
        ss, world, keep = _grid_setup(paper, (1.5, 1.5), (38.5, 38.5), validator)
        si = ss.getSpaceInformation()
        w = world if validator == "fcl" else None
        cases.append((label, ss, keep,
                      lambda si=si, w=w: AStar(si, grid=paper, world=w),
                      lambda si=si, w=w: ImprovedAStar(si, grid=paper, world=w)))
    free = maze_image()
    maze_grid = OccupancyGrid(~free, 1.0, name="maze450")
    ss_m = pixel_setup(free)
    si_m = ss_m.getSpaceInformation()
    cases.append(("maze 450x450, grid= (1-px cells), pixel lookup", ss_m, None,
                  lambda: AStar(si_m, grid=maze_grid), lambda: ImprovedAStar(si_m, grid=maze_grid)))
    cases.append(("maze 450x450, rasterised from the pixel lookup", ss_m, None,
                  lambda: AStar(si_m), lambda: ImprovedAStar(si_m)))
    for label, ss, _keep, make_a, make_i in cases:
        # interleaved (A, I, A, I, ...) so that a change of the machine's load hits both
        ta_runs, ti_runs, parts = [], [], []
        for _ in range(args.runs):
            t, pa = _median_solve(ss, make_a, 1, args.time)
            ta_runs.append(t)
            t, pl = _median_solve(ss, make_i, 1, args.time)
            ti_runs.append(t)
            mi = pl.last_run_metrics
            parts.append((pa.last_run_metrics.get("validate_time_s", 0.0),
                          mi.get("improve_time_s", 0.0), mi.get("validate_time_s", 0.0)))
        ta, ti = statistics.median(ta_runs), statistics.median(ti_runs)
        va, imp, vi = (statistics.median(c) * 1e3 for c in zip(*parts))
        print(f"| {label} | {ta * 1e3:.2f} | {ti * 1e3:.2f} | {ti / ta:.2f} | "
              f"{pl.last_run_metrics.get('final_stage')} | {va:.2f} | {imp:.2f} / {vi:.2f} |", flush=True)
    print()
    print(f"{args.paths} RRTConnect paths on the maze; total {clock}; ratio = ours / simplifyMax")
    print()
    print("| simplifier | total (ms) | median length | ratio to simplifyMax | invalid results |")
    print("|---|--:|--:|--:|--:|")
    raws = []
    for _ in range(args.paths):
        ss_m.clear()
        ss_m.setPlanner(og.RRTConnect(si_m))
        if ss_m.solve(10.0) and ss_m.haveExactSolutionPath():
            raws.append(og.PathGeometric(ss_m.getSolutionPath()))
    PathSimplifier(si_m, maze_grid).simplify(og.PathGeometric(raws[0]))  # warm the per-grid caches
    rows = {}
    for label, simplify in (
        ("OMPL simplifyMax", lambda p: og.PathSimplifier(si_m).simplifyMax(p)),
        ("PathSimplifier(si, grid)", lambda p: PathSimplifier(si_m, maze_grid).simplify(p)),
        ("PathSimplifier(si)", lambda p: PathSimplifier(si_m).simplify(p)),
    ):
        total, lengths, invalid = 0.0, [], 0
        for raw in raws:
            p = og.PathGeometric(raw)
            t0 = time.perf_counter()
            simplify(p)
            total += time.perf_counter() - t0
            lengths.append(p.length())
            invalid += not p.check()
        rows[label] = total
        print(f"| {label} | {total * 1e3:.1f} | {statistics.median(lengths):.1f} | "
              f"{total / rows['OMPL simplifyMax']:.2f} | {invalid} |", flush=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Planner measurements for docs/planners.md")
    parser.add_argument("what", choices=["penetration", "table", "overhead"])
    parser.add_argument(
        "--maps", type=Path, nargs="+", default=[m for m in DEFAULT_MAPS if m.exists()]
    )
    parser.add_argument("--runs", type=int, default=20, help="runs per sampling planner")
    parser.add_argument(
        "--grid-runs", type=int, default=3, help="runs per grid planner (deterministic)"
    )
    parser.add_argument("--time", type=float, default=1.0, help="time budget per run, seconds")
    parser.add_argument(
        "--fcl-time",
        type=float,
        default=2.0,
        help="penetration: time budget of the runs with the (slower, Python) FclMotionValidator",
    )
    parser.add_argument(
        "--validator",
        choices=["discrete", "fcl"],
        default="discrete",
        help="table: OMPL's default DiscreteMotionValidator or the exact FclMotionValidator",
    )
    parser.add_argument("--paths", type=int, default=10, help="overhead: RRTConnect paths to simplify")
    parser.add_argument("--cpu", action="store_true",
                        help="overhead: process CPU time instead of wall time (loaded machines)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    ou.setLogLevel(ou.LOG_ERROR)
    ou.RNG.setSeed(args.seed)
    if args.what == "penetration":
        run_penetration(args)
    elif args.what == "overhead":
        run_overhead(args)
    else:
        run_table(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
