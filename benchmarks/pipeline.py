"""
Where the time of the improved A* goes: search, improved (bisection + two-way
pruning) and smoothed (B-spline + repair), per map, for A* and JPS.

    python benchmarks/pipeline.py [--problems 10] [--repeat 3] [--maps a,b,...] [--cpu]

Maps: every shared Moving AI map (``../shared/data/movingai``; the 10 longest
problems of each scenario file) and ``maps/paper40.map`` (its one query,
(1.5, 1.5) -> (38.5, 38.5)). Each problem runs :func:`pipeline.plan` with
the default options except ``algorithm`` (``astar``: the paper's Euclidean
A*; ``jps``: jump point search, octile heuristic; ``dflt``: plan()'s
defaults, jump point search with the Euclidean heuristic); a stage's time is its
``time_s`` (the minimum over ``--repeat`` runs, default 3, after one warm-up run), and the table shows the
median over the problems. pyastar2d (``pip install pyastar2d``; C++ A*,
diagonal moves, cuts corners) runs the same problems in the same process.

Columns: ``ratio`` = (improved + smoothed) / search; ``pya/search`` =
pyastar2d time / our search time (> 1: ours is faster); ``whole ms`` = the
time of the whole ``plan()`` call (the same minimum over ``--repeat`` runs,
median over the problems), and ``rest ms`` = its part outside the three
stages' clocks (the metrics and collision flags of every stage, the endpoint
fix, the result objects): the median of whole - search - improved - smoothed.
``sample ms`` = the time of sampling the smoothed stage's final B-spline
alone (``smoothing.bspline_points`` on its control points at the default
spacing, no collision check, no repair round; median over the problems) and
``sample/search`` its median ratio to the search: a floor of the smoothed
stage's share of ``ratio`` at the default spacing.

``--cpu`` times everything (the library's stage clocks included) with this
thread's CPU time instead of wall time: on a machine shared with other jobs,
wall times mostly measure the scheduler.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from ompl_improved_astar import defaults
from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io.scenarios import read_scenarios
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.smoothing import bspline_points, smooth

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"
PAPER_MAP = ROOT / "maps" / "paper40.map"
PAPER_QUERY = ((1.5, 1.5), (38.5, 38.5))
# "dflt": plan()'s defaults (jump point search, Euclidean heuristic)
ALGORITHMS = {"astar": {"algorithm": "astar"}, "jps": {"algorithm": "jps", "heuristic": "octile"}, "dflt": {}}
STAGES = ("astar", "improved", "smoothed")


def problems(name: str, count: int):
    """(grid, [(start, goal, cells)]) of a map: its `count` longest scenario problems, or the paper query."""
    if name == "paper40":
        grid = OccupancyGrid.load(PAPER_MAP)
        return grid, [(PAPER_QUERY[0], PAPER_QUERY[1], False)]
    grid = OccupancyGrid.from_movingai(DATA / f"{name}.map")
    scen = DATA / f"{name}.map.scen"
    if not scen.exists():
        scen = DATA / f"{name}-random-1.scen"
    longest = sorted(read_scenarios(scen), key=lambda s: (s.optimal_length, s.index))[-count:]
    return grid, [(s.start, s.goal, True) for s in longest]


CLOCK = time.perf_counter


def pyastar2d_time(grid: OccupancyGrid, start, goal, cells: bool, repeat: int) -> float | None:
    try:
        import pyastar2d
    except ImportError:
        return None
    weights = np.where(grid.occupied, np.inf, 1.0).astype(np.float32)
    if cells:
        s, g = (int(start[1]), int(start[0])), (int(goal[1]), int(goal[0]))
    else:
        sc, gc = grid.world_to_cell(start), grid.world_to_cell(goal)
        s, g = (int(sc[1]), int(sc[0])), (int(gc[1]), int(gc[0]))
    best = float("inf")
    for _ in range(repeat):
        t0 = CLOCK()
        pyastar2d.astar_path(weights, s, g, allow_diagonal=True)
        best = min(best, CLOCK() - t0)
    return best


def sample_time(grid: OccupancyGrid, improved: np.ndarray, repeat: int) -> float:
    """The time of sampling the smoothed curve of ``improved`` alone (no collision checks), min over runs."""
    spacing = defaults.SPACING_CELLS * grid.resolution
    control = smooth(improved, GridSegmentChecker(grid), spacing).control_points
    best = float("inf")
    for _ in range(max(repeat, 1)):
        t0 = CLOCK()
        bspline_points(control, spacing)
        best = min(best, CLOCK() - t0)
    return best


def run_map(name: str, count: int, repeat: int) -> list[dict]:
    grid, probs = problems(name, count)
    rows = []
    pya = [pyastar2d_time(grid, s, g, c, repeat) for s, g, c in probs]
    for label, opts in ALGORITHMS.items():
        per_stage = {k: [] for k in STAGES}
        whole, samples = [], []
        plan(grid, probs[0][0], probs[0][1], cells=probs[0][2], **opts)  # warm-up (first-call costs)
        for s, g, c in probs:
            best = {k: float("inf") for k in STAGES}
            best_whole = float("inf")
            for _ in range(repeat):
                t0 = CLOCK()
                r = plan(grid, s, g, cells=c, **opts)
                best_whole = min(best_whole, CLOCK() - t0)
                for k in STAGES:
                    best[k] = min(best[k], r.stages[k].time_s)
            for k in STAGES:
                per_stage[k].append(best[k])
            whole.append(best_whole)
            samples.append(sample_time(grid, r.stages["improved"].points, repeat))
        med = {k: statistics.median(v) for k, v in per_stage.items()}
        # the ratio per problem, then its median (robust to one slow search)
        ratios = [(i + m) / a for a, i, m in zip(per_stage["astar"], per_stage["improved"], per_stage["smoothed"])]
        pya_ratio = None if None in pya else statistics.median(p / a for p, a in zip(pya, per_stage["astar"]))
        rows.append(dict(map=name, algorithm=label, problems=len(probs), **{f"{k}_ms": 1e3 * v for k, v in med.items()},
                         ratio=statistics.median(ratios),
                         pyastar2d_ms=None if None in pya else 1e3 * statistics.median(pya),
                         pya_over_search=pya_ratio, whole_ms=1e3 * statistics.median(whole),
                         rest_ms=1e3 * statistics.median(w - a - i - m for w, a, i, m in zip(
                             whole, per_stage["astar"], per_stage["improved"], per_stage["smoothed"])),
                         sample_ms=1e3 * statistics.median(samples),
                         sample_over_search=statistics.median(t / a for t, a in zip(samples, per_stage["astar"]))))
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--problems", type=int, default=10, help="longest problems per map (default 10)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per problem, the minimum is kept (default 3)")
    ap.add_argument("--maps", default=None, help="comma-separated map names (default: all shared maps + paper40)")
    ap.add_argument("--cpu", action="store_true", help="thread CPU time instead of wall time (loaded machines)")
    args = ap.parse_args(argv)
    if args.cpu:
        global CLOCK
        CLOCK = time.thread_time
        time.perf_counter = time.thread_time  # the library's stage clocks read time.perf_counter
    if args.maps:
        names = args.maps.split(",")
    else:
        names = sorted(p.stem for p in DATA.glob("*.map")) + ["paper40"]
    header = (f"{'map':<18} {'algo':<5} {'n':>3} {'search ms':>10} {'improved ms':>12} {'smoothed ms':>12} "
              f"{'ratio':>7} {'pyastar2d ms':>13} {'pya/search':>10} {'whole ms':>9} {'rest ms':>8} {'sample ms':>9} "
              f"{'sample/search':>13}")
    print(header)
    print("-" * len(header))
    for name in names:
        for r in run_map(name, args.problems, args.repeat):
            pya = "n/a" if r["pyastar2d_ms"] is None else f"{r['pyastar2d_ms']:.3f}"
            pr = "n/a" if r["pya_over_search"] is None else f"{r['pya_over_search']:.2f}"
            print(f"{r['map']:<18} {r['algorithm']:<5} {r['problems']:>3} {r['astar_ms']:>10.3f} {r['improved_ms']:>12.3f} "
                  f"{r['smoothed_ms']:>12.3f} {r['ratio']:>7.2f} {pya:>13} {pr:>10} {r['whole_ms']:>9.3f} "
                  f"{r['rest_ms']:>8.3f} {r['sample_ms']:>9.3f} {r['sample_over_search']:>13.2f}", flush=True)
    print("ratio = (improved + smoothed) / search, median over problems; pya/search > 1: our search is faster;",
          "whole = the plan() call, rest = whole - the stages; sample = the smoothed curve's sampling alone; clock:", "thread CPU time" if args.cpu else "wall time")


if __name__ == "__main__":
    main()
