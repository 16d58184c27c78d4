"""
How near the true shortest are our paths, and at what time? For each problem
the exact Euclidean shortest path (same blocked set as the grid line of sight)
is the reference, and every method is measured as the excess

    ratio = length / optimum - 1   (percent)

and by its own wall time.

Lengths: 8-connected A*, 4-connected A*, improved A* (bisection k = 2 and the
paper's single two-way pruning round, ``pruning="paper"``), pruning repeated
until no gain (``"repeat"``), the path pulled taut (``"taut"``, the shortest
homotopic path, see ``taut.py``), the cubic B-spline of the paper pipeline,
and "exact": ``shortest.shortest_path`` with its default method, the stage
``plan(shortest=True)`` adds. The improved stages start from the 8-connected
A* path. Two yardsticks that are not stages: "best pruning", the shortest path
through a subsequence of the bisected (k = 2) A* path by exact dynamic
programming over all visible pairs (what an optimal, not greedy, pruning of
those points gives), and "paper, cc", the paper pipeline on an 8-connected A*
*with* corner cutting.

The optimum: ``shortest_path(method="visibility")`` (the visibility-graph
search, independent of the default method; with a ``shortest_path`` that has
no ``method`` keyword the one method serves as both). It can take minutes on
maze512-1-0, so it runs under ``--reference-budget`` seconds per problem;
past that the exact method's length is the optimum for that problem and the
check column counts it as unchecked. "exact = optimum" is the check:
problems where the exact method's length is within 1e-6 (absolute, cells
scale) of the reference, out of those the reference finished.

Times, per problem, median / max in ms: the grid search (A*, the pipeline's
search, and JPS, the fastest exact grid search of the library), each
post-processing stage alone (paper, repeat, taut, smoothed: the B-spline
after the paper's pruning), exact (the whole ``shortest_path`` call), and the
reference. "exact / search" is the median over the problems of the exact
time over the faster of the two searches.

Problems: the bundled maps/paper40.map query of ``ompl-improved-astar
reproduce`` (cell (1, 1) -> (38, 38)), and the Moving AI scenarios of every
shared map (every n-th problem, see ``MAPS``; ``--stride MAP=N`` overrides),
a spread over the scenario buckets (short to long). ``--quick``: 5 problems
per map spread evenly over its scenario file, and a 5 s reference budget.
Problems whose start and goal coincide are skipped (ratio undefined).

Run from the project root::

    python benchmarks/near_shortest.py                      # every map, markdown tables on stdout
    python benchmarks/near_shortest.py --quick              # a small run of every map
    python benchmarks/near_shortest.py --maps arena Paris_1_256 --json out.json
    python benchmarks/near_shortest.py --stride Paris_1_256=50 --stride 64room_005=100
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import shlex
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io import default_query, load_movingai, read_scenarios
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.search import astar
from ompl_improved_astar.shortest import ShortestResult, shortest_path
from ompl_improved_astar.simplify import bisect

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"
#: map name -> (map file, scenario file or None, default stride)
MAPS = {
    "paper40": (ROOT / "maps" / "paper40.map", None, 1),
    "arena": (DATA / "arena.map", DATA / "arena.map.scen", 1),
    "random-32-32-20": (DATA / "random-32-32-20.map", DATA / "random-32-32-20-random-1.scen", 1),
    "random-64-64-20": (DATA / "random-64-64-20.map", DATA / "random-64-64-20-random-1.scen", 1),
    "Paris_1_256": (DATA / "Paris_1_256.map", DATA / "Paris_1_256.map.scen", 5),
    "64room_005": (DATA / "64room_005.map", DATA / "64room_005.map.scen", 10),
    "Paris_1_1024": (DATA / "Paris_1_1024.map", DATA / "Paris_1_1024.map.scen", 200),
    "maze512-1-0": (DATA / "maze512-1-0.map", DATA / "maze512-1-0.map.scen", 1000),
}
#: length columns (percent over the optimum)
STAGES = ("A* 8-conn", "A* 4-conn", "paper", "repeat", "taut", "smoothed", "exact", "best pruning", "paper, cc")
#: time columns (ms per problem)
TIMES = ("A*", "JPS", "paper", "repeat", "taut", "smoothed", "exact", "reference")
#: |exact - reference| allowed, cells (the issue's 1e-6)
EXACT_TOL = 1e-6
QUICK_PROBLEMS = 5
QUICK_BUDGET_S = 5.0
DEFAULT_BUDGET_S = 60.0


def problems(name: str, stride: int | None = None, count: int | None = None):
    """
    (grid, [(start, goal) world points]) of one map: every ``stride``-th
    scenario, or ``count`` spread evenly over the file (first and last included).
    """
    map_path, scen_path, default_stride = MAPS[name]
    grid = load_movingai(map_path)
    if scen_path is None:
        return grid, [tuple(np.asarray(p, dtype=float) for p in default_query(grid))]
    scen = read_scenarios(scen_path)
    if count is not None:
        scen = [scen[i] for i in np.unique(np.linspace(0, len(scen) - 1, count).round().astype(int))]
    else:
        scen = scen[:: stride or default_stride]
    return grid, [(grid.cell_to_world(s.start), grid.cell_to_world(s.goal)) for s in scen]


def best_pruning(points: np.ndarray, checker) -> float:
    """
    Length of the shortest path through a subsequence of ``points`` (first and
    last kept, consecutive kept points mutually visible): the best any pruning
    of these points can do. Exact DP over all pairs, O(n^2) segment checks.
    """
    n = len(points)
    best = np.full(n, math.inf)
    best[0] = 0.0
    for i in range(n - 1):
        j = np.arange(i + 1, n)
        d = best[i] + np.linalg.norm(points[j] - points[i], axis=1)
        better = d < best[j]
        if not better.any():
            continue
        j, d = j[better], d[better]
        ok = checker.many(np.broadcast_to(points[i], (len(j), 2)), points[j])
        best[j[ok]] = d[ok]
    return float(best[-1])


# -- the optimum ---------------------------------------------------------------------------------


class ReferenceTimeout(Exception):
    """The reference search ran past its budget."""


class _DeadlineChecker:
    """The exact grid checker, raising ReferenceTimeout once ``deadline`` (perf_counter) has passed."""

    def __init__(self, grid: OccupancyGrid, deadline: float):
        self.inner = GridSegmentChecker(grid)
        self.deadline = deadline

    def _check_time(self) -> None:
        if time.perf_counter() > self.deadline:
            raise ReferenceTimeout

    def __call__(self, p, q) -> bool:
        self._check_time()
        return bool(self.inner(p, q))

    def many(self, p, q):
        self._check_time()
        return self.inner.many(p, q)


def has_methods() -> bool:
    """True iff ``shortest_path`` takes ``method=`` (a default method beside "visibility")."""
    return "method" in inspect.signature(shortest_path).parameters


def reference(grid: OccupancyGrid, start, goal, budget_s: float) -> ShortestResult | None:
    """The visibility-graph optimum, or None past ``budget_s`` seconds."""
    kwargs: dict[str, Any] = {"method": "visibility"} if has_methods() else {}
    try:
        return shortest_path(grid, start, goal, checker=_DeadlineChecker(grid, time.perf_counter() + budget_s),
                             **kwargs)
    except ReferenceTimeout:
        return None


# -- one problem ---------------------------------------------------------------------------------


def measure(grid: OccupancyGrid, start, goal, budget_s: float = DEFAULT_BUDGET_S,
            best: bool = True) -> dict | None:
    """Lengths (m) and times (s) of every column for one problem; None when start = goal or no path."""
    checker = GridSegmentChecker(grid)
    exact = shortest_path(grid, start, goal)
    if not exact.found or exact.length <= 0:
        return None
    ref = reference(grid, start, goal, budget_s) if has_methods() else exact
    optimum = exact.length if ref is None else ref.length
    p8 = plan(grid, start, goal, connectivity=8, pruning="paper", checker=checker)
    p8r = plan(grid, start, goal, connectivity=8, pruning="repeat", smoothing=False, checker=checker)
    p8t = plan(grid, start, goal, connectivity=8, pruning="taut", smoothing=False, checker=checker)
    p4 = plan(grid, start, goal, connectivity=4, smoothing=False, checker=checker)
    pcc = plan(grid, start, goal, connectivity=8, corner_cutting=True, smoothing=False, checker=checker)
    jps = astar(grid, start, goal, algorithm="jps")
    lengths = {
        "A* 8-conn": p8.stages["astar"].metrics["length"],
        "A* 4-conn": p4.stages["astar"].metrics["length"],
        "paper": p8.stages["improved"].metrics["length"],
        "repeat": p8r.stages["improved"].metrics["length"],
        "taut": p8t.stages["improved"].metrics["length"],
        "smoothed": p8.stages["smoothed"].metrics["length"],
        "exact": exact.length,
        "best pruning": best_pruning(bisect(p8.stages["astar"].points, 2), checker) if best else math.nan,
        "paper, cc": pcc.stages["improved"].metrics["length"],
    }
    times = {
        "A*": p8.stages["astar"].time_s,
        "JPS": jps.time_s,
        "paper": p8.stages["improved"].time_s,
        "repeat": p8r.stages["improved"].time_s,
        "taut": p8t.stages["improved"].time_s,
        "smoothed": p8.stages["smoothed"].time_s,
        "exact": exact.time_s,
        "reference": math.nan if ref is None else ref.time_s,
    }
    return {
        "start": [float(v) for v in start],
        "goal": [float(v) for v in goal],
        "optimum": optimum,
        "reference_done": ref is not None,
        "exact_error": None if ref is None else abs(exact.length - ref.length),
        "exact_free": bool(checker.many(exact.path[:-1], exact.path[1:]).all()),
        "smoothed_collision_free": bool(p8.stages["smoothed"].extras["collision_free"]),
        "lengths": lengths,
        "times_s": times,
        "ratio_pct": {k: 100.0 * (v / optimum - 1.0) for k, v in lengths.items()},
    }


# -- tables --------------------------------------------------------------------------------------


def _stat(values: list[float], how: Callable[[np.ndarray], float]) -> float:
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    return float(how(v)) if len(v) else math.nan


def summarise(rows: list[dict], grid: OccupancyGrid | None = None) -> dict:
    out: dict[str, Any] = {"n": len(rows)}
    for k in STAGES:
        r = [row["ratio_pct"][k] for row in rows]
        out[k] = (_stat(r, np.mean), _stat(r, np.max))
    for k in TIMES:
        t = [row["times_s"][k] * 1e3 for row in rows]
        out[f"{k} ms"] = (_stat(t, np.median), _stat(t, np.max))
    checked = [row["exact_error"] for row in rows if row["reference_done"]]
    out["checked"] = len(checked)
    out["exact_ok"] = sum(e <= EXACT_TOL * (grid.resolution if grid else 1.0) for e in checked)
    out["exact_max_err"] = max(checked) if checked else math.nan
    out["exact_unsafe"] = sum(not row["exact_free"] for row in rows)
    out["exact_over_search"] = _stat(
        [row["times_s"]["exact"] / min(row["times_s"]["A*"], row["times_s"]["JPS"]) for row in rows], np.median)
    out["below"] = min(min(v for k, v in row["ratio_pct"].items() if k != "exact" and math.isfinite(v))
                       for row in rows)
    out["unsafe_smoothed"] = sum(not row["smoothed_collision_free"] for row in rows)
    return out


def _pair(v: tuple[float, float], fmt: str) -> str:
    # an exact length equal to the optimum up to rounding prints as 0, not -0
    return " / ".join("-" if not math.isfinite(x) else format(0.0 if abs(x) < 1e-9 else x, fmt) for x in v)


def length_table(summary: dict) -> str:
    head = ["map", "problems", *STAGES, "exact = optimum"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for name, s in summary.items():
        cells = [name, str(s["n"])] + [_pair(s[k], ".3f") for k in STAGES]
        cells.append(f"{s['exact_ok']}/{s['checked']}" + (f" of {s['n']}" if s["checked"] < s["n"] else ""))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def time_table(summary: dict) -> str:
    head = ["map", *TIMES, "exact / search"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for name, s in summary.items():
        cells = [name] + [_pair(s[f"{k} ms"], ".3g") for k in TIMES] + [f"{s['exact_over_search']:.3g}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", nargs="+", choices=list(MAPS), default=list(MAPS),
                    help="maps to run (default: all)")
    ap.add_argument("--stride", action="append", default=[], metavar="MAP=N", help="every N-th problem of MAP")
    ap.add_argument("--quick", action="store_true",
                    help=f"{QUICK_PROBLEMS} problems per map spread over its scenarios, reference budget "
                    f"{QUICK_BUDGET_S:g} s, no 'best pruning'")
    ap.add_argument("--reference-budget", type=float, default=None, metavar="S",
                    help=f"seconds per problem for the visibility-graph reference (default {DEFAULT_BUDGET_S:g}; "
                    f"--quick {QUICK_BUDGET_S:g})")
    ap.add_argument("--json", metavar="FILE", help="also write per-problem rows and the summary as JSON")
    args = ap.parse_args(argv)
    strides = {k: v[2] for k, v in MAPS.items()}
    for item in args.stride:
        name, _, n = item.partition("=")
        if name not in MAPS or not n.isdigit() or int(n) < 1:
            ap.error(f"--stride wants MAP=N with MAP in {', '.join(MAPS)} and N >= 1, got {item!r}")
        strides[name] = int(n)
    budget = args.reference_budget or (QUICK_BUDGET_S if args.quick else DEFAULT_BUDGET_S)
    print("command: " + " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]))
    picks = (f"{QUICK_PROBLEMS} problems spread over each scenario file" if args.quick
             else "strides: " + ", ".join(f"{m}={strides[m]}" for m in args.maps))
    ref_name = 'shortest_path(method="visibility")' if has_methods() else "shortest_path (one method)"
    print(f"{picks}; reference {ref_name}, budget {budget:g} s per problem\n")
    t0 = time.perf_counter()
    summary, everything = {}, {}
    for name in args.maps:
        grid, queries = problems(name, strides[name], QUICK_PROBLEMS if args.quick else None)
        rows, skipped = [], 0
        for s, g in tqdm(queries, desc=name, file=sys.stderr, leave=False):
            row = measure(grid, s, g, budget, best=not args.quick)
            if row is None:
                skipped += 1
                continue
            rows.append(row)
        summary[name] = summarise(rows, grid)
        summary[name]["skipped"] = skipped
        everything[name] = rows
    print("Excess length over the exact Euclidean shortest path, percent (length / optimum - 1), "
          "mean / max over the problems; 'exact = optimum': problems where the exact method's length "
          f"is within {EXACT_TOL:g} of the reference, out of those the reference finished.\n")
    print(length_table(summary))
    print("\nTime per problem, ms, median / max: the grid search (A*, JPS), each stage alone, the exact "
          "method and the reference; 'exact / search': median of exact time / the faster search's.\n")
    print(time_table(summary))
    notes = [f"{m}: {s['skipped']} skipped (start = goal)" for m, s in summary.items() if s["skipped"]]
    notes += [f"{m}: {s['unsafe_smoothed']} smoothed curves not collision-free" for m, s in summary.items()
              if s["unsafe_smoothed"]]
    notes += [f"{m}: {s['exact_unsafe']} exact paths not collision-free" for m, s in summary.items()
              if s["exact_unsafe"]]
    bad = {m: s for m, s in summary.items() if s["exact_ok"] < s["checked"]}
    notes += [f"{m}: exact differs from the reference on {s['checked'] - s['exact_ok']} problems "
              f"(max {s['exact_max_err']:.3g})" for m, s in bad.items()]
    worst_below = min(s["below"] for s in summary.values())
    notes.append(f"smallest ratio seen over all stages: {worst_below:.2e} % (must be >= 0 up to rounding)")
    print("\n" + "\n".join(notes))
    print(f"\ntotal time {time.perf_counter() - t0:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps({"summary": summary, "rows": everything}, indent=1))
    if worst_below < -1e-6 or bad:  # a path shorter than the optimum, or an inexact "exact": a bug
        print("ERROR: some path is shorter than the optimum, or the exact method is not exact", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
