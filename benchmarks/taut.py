"""
Taut pruning (``pruning="taut"``) against the exact optimum and against the
search, per map, in one process.

For each problem of each map (every n-th Moving AI scenario, ``--stride``):

* ``plan(..., algorithm=A, pruning="taut")`` for A = ``astar`` and ``jps``
  (the same optimal grid length, usually different paths): the taut length
  over the exact optimum (``shortest.shortest_path``, ``--method``: the
  compiled ``mesh`` search by default, or the slow independent ``visibility``
  graph), the taut stage's time over the search stage's time of the same plan;
* with ``--smooth``: the smoothed curve on the taut path (A* path), its length
  over the taut path's and whether it is collision-free (the smoothing's
  guarantee).

The visibility references are slow on the large maps (seconds to minutes
per problem), so references are cached in a JSON file (``--ref-cache``, keyed by map and
query) and re-used by later runs. On a map without obstacle islands
(maze512-1-0) every path between two points is homotopic, so the taut path is
the optimum by construction; ``--no-ref MAP`` skips the reference there and
reports taut / A* path only.

Times are the pipeline's own stage times (``PlanResult.stages[...].time_s``),
so the ratios compare what a user sees, Python overhead included; ratio
columns are medians and means of the per-problem ratios (each problem's taut
stage against its own search stage, in the same process, a few microseconds
apart). ``--repeat R`` plans every problem R times and keeps the fastest
times (less noise on a shared machine). ``--cpu`` times everything (the
library's stage clocks included) with this thread's CPU time instead of wall
time: on a machine shared with other jobs, wall times mostly measure the
scheduler.

Run from the project root::

    python benchmarks/taut.py                                   # default maps and strides
    python benchmarks/taut.py --maps random-32-32-20 --stride random-32-32-20=1
    python benchmarks/taut.py --smooth --json /tmp/taut.json
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.io import load_movingai, read_scenarios
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.shortest import shortest_path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"
#: map name -> (map file, scenario file, default stride)
MAPS = {
    "arena": ("arena.map", "arena.map.scen", 1),
    "random-32-32-20": ("random-32-32-20.map", "random-32-32-20-random-1.scen", 1),
    "random-64-64-20": ("random-64-64-20.map", "random-64-64-20-random-1.scen", 2),
    "Paris_1_256": ("Paris_1_256.map", "Paris_1_256.map.scen", 10),
    "64room_005": ("64room_005.map", "64room_005.map.scen", 20),
    "Paris_1_1024": ("Paris_1_1024.map", "Paris_1_1024.map.scen", 200),
    "maze512-1-0": ("maze512-1-0.map", "maze512-1-0.map.scen", 1000),
}
ALGORITHMS = ("astar", "jps")


def problems(name: str, stride: int):
    """(grid, [(start cell, goal cell)]) of one map, start != goal."""
    map_file, scen_file, _ = MAPS[name]
    grid = load_movingai(DATA / map_file)
    scen = read_scenarios(DATA / scen_file)[::stride]
    return grid, [(tuple(s.start), tuple(s.goal)) for s in scen if tuple(s.start) != tuple(s.goal)]


def reference(grid, name: str, s, g, cache: dict, method: str) -> float:
    key = f"{name}:{s[0]},{s[1]}:{g[0]},{g[1]}" + ("" if method == "visibility" else f":{method}")
    if key not in cache:
        cache[key] = float(shortest_path(grid, s, g, cells=True, method=method).length)
    return cache[key]


def measure(grid, s, g, *, repeat: int, smooth: bool) -> dict:
    checker = GridSegmentChecker(grid)
    row: dict = {}
    for alg in ALGORITHMS:
        best = None
        for _ in range(repeat):
            r = plan(grid, s, g, cells=True, algorithm=alg, pruning="taut", smoothing=False, checker=checker)
            t = (r.stages["astar"].time_s, r.stages["improved"].time_s)
            best = t if best is None else (min(best[0], t[0]), min(best[1], t[1]))
        row[alg] = {"length": r.stages["improved"].metrics["length"], "search_s": best[0], "taut_s": best[1],
                    "grid_length": r.stages["astar"].metrics["length"]}
    if smooth:
        r = plan(grid, s, g, cells=True, pruning="taut", smoothing=True, checker=checker)
        sm = r.stages["smoothed"]
        row["smoothed"] = {"length": sm.metrics["length"], "taut": r.stages["improved"].metrics["length"],
                           "collision_free": bool(sm.extras["collision_free"]),
                           "fallback": bool(sm.extras.get("fallback", False)),
                           "samples": len(sm.points)}
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", nargs="+", choices=list(MAPS), default=list(MAPS))
    ap.add_argument("--stride", action="append", default=[], metavar="MAP=N", help="every N-th problem of MAP")
    ap.add_argument("--no-ref", action="append", default=[], choices=list(MAPS), metavar="MAP",
                    help="no exact reference on MAP (ratios against the taut length itself are then 1)")
    ap.add_argument("--method", choices=("mesh", "visibility"), default="mesh",
                    help="shortest_path method of the exact reference (both exact; visibility is the slow "
                         "independent one)")
    ap.add_argument("--ref-cache", default="/tmp/taut_refs.json", help="JSON cache of exact reference lengths")
    ap.add_argument("--repeat", type=int, default=3, help="plans per problem; fastest times kept")
    ap.add_argument("--smooth", action="store_true", help="also smooth the taut path (length, collision-free)")
    ap.add_argument("--json", metavar="FILE", help="per-problem rows")
    ap.add_argument("--cpu", action="store_true", help="thread CPU time instead of wall time (loaded machines)")
    args = ap.parse_args(argv)
    if args.cpu:
        time.perf_counter = time.thread_time  # the library's stage clocks read time.perf_counter
    strides = {k: v[2] for k, v in MAPS.items()}
    for item in args.stride:
        name, _, n = item.partition("=")
        if name not in MAPS or not n.isdigit() or int(n) < 1:
            ap.error(f"--stride wants MAP=N with MAP in {', '.join(MAPS)} and N >= 1, got {item!r}")
        strides[name] = int(n)
    cache_path = Path(args.ref_cache)
    cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}
    print("command: " + " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]))
    print(f"strides: {', '.join(f'{m}={strides[m]}' for m in args.maps)}; clock: "
          f"{'thread CPU time' if args.cpu else 'wall time'}\n")
    head = ["map", "problems", "taut/opt mean (A*)", "max (A*)", "taut/opt mean (JPS)", "max (JPS)",
            "taut/A* time median", "mean", "taut/JPS time median", "mean", "A* ms", "JPS ms", "taut ms",
            "taut ms / A* ms", "taut ms / JPS ms"]
    if args.smooth:
        head += ["smoothed/taut mean", "max", "colliding"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    everything = {}
    t0 = time.perf_counter()
    worst_below = 0.0
    for name in args.maps:
        grid, queries = problems(name, strides[name])
        rows = []
        for s, g in queries:
            row = measure(grid, s, g, repeat=max(1, args.repeat), smooth=args.smooth)
            if name in args.no_ref:
                row["optimum"] = row["astar"]["length"]
            else:
                row["optimum"] = reference(grid, name, s, g, cache, args.method)
                cache_path.write_text(json.dumps(cache))
            row["start"], row["goal"] = list(map(int, s)), list(map(int, g))
            rows.append(row)
        everything[name] = rows
        ra = np.array([r["astar"]["length"] / r["optimum"] for r in rows])
        rj = np.array([r["jps"]["length"] / r["optimum"] for r in rows])
        worst_below = min(worst_below, float(ra.min() - 1), float(rj.min() - 1))
        ta = np.array([r["astar"]["taut_s"] / r["astar"]["search_s"] for r in rows])
        tj = np.array([r["jps"]["taut_s"] / r["jps"]["search_s"] for r in rows])
        ms = [np.mean([r[a][k] for r in rows]) * 1e3 for a, k in (("astar", "search_s"), ("jps", "search_s"),
                                                                   ("astar", "taut_s"))]
        cells = [name, str(len(rows)), f"{ra.mean():.5f}", f"{ra.max():.4f}", f"{rj.mean():.5f}", f"{rj.max():.4f}",
                 f"{np.median(ta):.2f}", f"{ta.mean():.2f}", f"{np.median(tj):.2f}", f"{tj.mean():.2f}"]
        cells += [f"{v:.3f}" for v in ms] + [f"{ms[2] / ms[0]:.2f}", f"{ms[2] / ms[1]:.2f}"]
        if args.smooth:
            sr = np.array([r["smoothed"]["length"] / r["smoothed"]["taut"] for r in rows])
            bad = sum(not r["smoothed"]["collision_free"] for r in rows)
            cells += [f"{sr.mean():.5f}", f"{sr.max():.5f}", str(bad)]
        lines.append("| " + " | ".join(cells) + " |")
        print(f"{name}: done ({len(rows)} problems)", file=sys.stderr)
    print(f"Length: taut / exact optimum (shortest_path, method={args.method!r}). Time: the taut stage over the "
          "search stage of the same plan (per-problem ratios: median, mean; fastest of --repeat plans), and "
          "the ratio of the mean stage times.\n")
    print("\n".join(lines))
    print(f"\nsmallest taut/optimum - 1: {worst_below:.2e} (must be >= 0 up to rounding)")
    print(f"total time {time.perf_counter() - t0:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(everything, indent=1))
    return 1 if worst_below < -1e-9 else 0


if __name__ == "__main__":
    raise SystemExit(main())
