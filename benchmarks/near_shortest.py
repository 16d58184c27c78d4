"""
How near the true shortest are our paths? For each problem, the exact
Euclidean shortest path (``shortest.shortest_path``, visibility graph over the
convex obstacle corners, same blocked set as the grid line of sight) is the
reference, and every stage of ``pipeline.plan`` is measured as the excess

    ratio = length / true shortest - 1   (percent)

Stages: 8-connected A*, 4-connected A*, improved A* (bisection k = 2 and the
paper's single two-way pruning round, ``pruning="paper"``), improved A* with
pruning repeated until no gain (``pruning="repeat"``), and the cubic B-spline
of the paper pipeline (8-connected, ``pruning="paper"``). The improved stages
start from the 8-connected A* path. One more column, "best pruning", is not a
stage of ours but a yardstick for the pruning alone: the shortest path through
a subsequence of the bisected (k = 2) 8-connected A* path, by exact dynamic
programming over all visible pairs; it is what an optimal (not greedy)
pruning of those points would give. And "improved (paper, cc)": the paper
pipeline on an 8-connected A* *with* corner cutting (a diagonal move needs one
free side cell, not two), whose grid route may pass the diagonal gaps the
exact line of sight allows. "improved (taut)": ``pruning="taut"``, the A* path
pulled taut (shortest homotopic path; see ``taut.py``).

Times (ms, mean per problem): the A* stage, the paper's improved stage, the
taut stage; "taut > A*" counts the problems whose taut stage took longer than
their A* stage (the first query of a map also builds its island labels).

Problems: the bundled maps/paper40.map query of ``ompl-improved-astar
reproduce`` (cell (1, 1) -> (38, 38)), and the Moving AI scenarios of
arena, random-32-32-20, random-64-64-20, Paris_1_256 and 64room_005 (every
n-th problem, see ``MAPS``; ``--stride MAP=N`` overrides); Paris_1_1024 and
maze512-1-0 on request (``--maps``), where the exact reference takes seconds
to minutes per problem. Problems whose start and goal coincide are skipped
(ratio undefined).

Run from the project root::

    /work/venv/bin/python benchmarks/near_shortest.py                 # markdown table on stdout
    /work/venv/bin/python benchmarks/near_shortest.py --json out.json # plus per-problem rows
    /work/venv/bin/python benchmarks/near_shortest.py --stride Paris_1_256=50 --stride 64room_005=100
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io import default_query, load_movingai, read_scenarios
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.shortest import shortest_path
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
    "maze512-1-0": (DATA / "maze512-1-0.map", DATA / "maze512-1-0.map.scen", 1500),
}
#: maps run without --maps (the exact reference is slow on the other two)
DEFAULT_MAPS = ("paper40", "arena", "random-32-32-20", "random-64-64-20", "Paris_1_256", "64room_005")
STAGES = ("A* 8-conn", "A* 4-conn", "improved (paper)", "improved (repeat)", "smoothed", "best pruning",
          "improved (paper, cc)", "improved (taut)")
TIMES = ("A* 8-conn", "improved (paper)", "improved (taut)")


def problems(name: str, stride: int):
    """(grid, [(start, goal) world points]) of one map."""
    map_path, scen_path, _ = MAPS[name]
    grid = load_movingai(map_path)
    if scen_path is None:
        return grid, [tuple(np.asarray(p, dtype=float) for p in default_query(grid))]
    scen = read_scenarios(scen_path)[::stride]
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


def measure(grid: OccupancyGrid, start, goal) -> dict | None:
    checker = GridSegmentChecker(grid)
    ref = shortest_path(grid, start, goal, checker=checker)
    if not ref.found or ref.length <= 0:
        return None
    p8 = plan(grid, start, goal, connectivity=8, pruning="paper", checker=checker)
    p8r = plan(grid, start, goal, connectivity=8, pruning="repeat", smoothing=False, checker=checker)
    p4 = plan(grid, start, goal, connectivity=4, smoothing=False, checker=checker)
    pcc = plan(grid, start, goal, connectivity=8, corner_cutting=True, smoothing=False, checker=checker)
    p8t = plan(grid, start, goal, connectivity=8, pruning="taut", smoothing=False, checker=checker)
    lengths = {
        "A* 8-conn": p8.stages["astar"].metrics["length"],
        "A* 4-conn": p4.stages["astar"].metrics["length"],
        "improved (paper)": p8.stages["improved"].metrics["length"],
        "improved (repeat)": p8r.stages["improved"].metrics["length"],
        "smoothed": p8.stages["smoothed"].metrics["length"],
        "best pruning": best_pruning(bisect(p8.stages["astar"].points, 2), checker),
        "improved (paper, cc)": pcc.stages["improved"].metrics["length"],
        "improved (taut)": p8t.stages["improved"].metrics["length"],
    }
    times = {
        "A* 8-conn": p8.stages["astar"].time_s,
        "improved (paper)": p8.stages["improved"].time_s,
        "improved (taut)": p8t.stages["improved"].time_s,
    }
    return {
        "start": [float(v) for v in start],
        "goal": [float(v) for v in goal],
        "shortest": ref.length,
        "shortest_time_s": ref.time_s,
        "shortest_bends": len(ref.path) - 2,
        "smoothed_collision_free": bool(p8.stages["smoothed"].extras["collision_free"]),
        "lengths": lengths,
        "times_s": times,
        "taut_astar_time_s": p8t.stages["astar"].time_s,
        "ratio_pct": {k: 100.0 * (v / ref.length - 1.0) for k, v in lengths.items()},
    }


def summarise(rows: list[dict]) -> dict:
    out = {"n": len(rows)}
    for k in STAGES:
        r = np.array([row["ratio_pct"][k] for row in rows])
        out[k] = (float(r.mean()), float(r.max()), float(np.mean(r < 1e-7) * 100))
    for k in TIMES:
        out[f"{k} ms"] = float(np.mean([row["times_s"][k] for row in rows]) * 1e3)
    out["taut slower"] = int(sum(row["times_s"]["improved (taut)"] > row["taut_astar_time_s"] for row in rows))
    out["shortest_ms"] = float(np.mean([row["shortest_time_s"] for row in rows]) * 1e3)
    out["shortest_ms_max"] = float(np.max([row["shortest_time_s"] for row in rows]) * 1e3)
    out["below"] = min(min(row["ratio_pct"].values()) for row in rows)
    out["unsafe_smoothed"] = sum(not row["smoothed_collision_free"] for row in rows)
    return out


def table(summary: dict) -> str:
    head = (["map", "problems"] + list(STAGES) + ["improved (paper) exact", "improved (taut) exact"]
            + [f"{k} ms" for k in TIMES] + ["taut > A*", "shortest ms mean / max"])
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for name, s in summary.items():
        cells = [name, str(s["n"])]
        cells += [f"{s[k][0]:.2f} / {s[k][1]:.2f}" for k in STAGES]
        cells += [f"{s['improved (paper)'][2]:.0f} %", f"{s['improved (taut)'][2]:.0f} %"]
        cells += [f"{s[f'{k} ms']:.3f}" for k in TIMES] + [str(s["taut slower"])]
        cells += [f"{s['shortest_ms']:.1f} / {s['shortest_ms_max']:.0f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", nargs="+", choices=list(MAPS), default=list(DEFAULT_MAPS),
                    help=f"maps to run (default: {', '.join(DEFAULT_MAPS)})")
    ap.add_argument("--stride", action="append", default=[], metavar="MAP=N", help="every N-th problem of MAP")
    ap.add_argument("--json", metavar="FILE", help="also write per-problem rows and the summary as JSON")
    args = ap.parse_args(argv)
    strides = {k: v[2] for k, v in MAPS.items()}
    for item in args.stride:
        name, _, n = item.partition("=")
        if name not in MAPS or not n.isdigit() or int(n) < 1:
            ap.error(f"--stride wants MAP=N with MAP in {', '.join(MAPS)} and N >= 1, got {item!r}")
        strides[name] = int(n)
    print("command: " + " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]))
    print(f"strides: {', '.join(f'{m}={strides[m]}' for m in args.maps)}\n")
    t0 = time.perf_counter()
    summary, everything = {}, {}
    for name in args.maps:
        grid, queries = problems(name, strides[name])
        rows, skipped = [], 0
        for s, g in tqdm(queries, desc=name, file=sys.stderr, leave=False):
            row = measure(grid, s, g)
            if row is None:
                skipped += 1
                continue
            rows.append(row)
        summary[name] = summarise(rows)
        summary[name]["skipped"] = skipped
        everything[name] = rows
    print("Excess length over the exact Euclidean shortest path, percent (length / shortest - 1), "
          "mean / max over the problems; 'exact' = share of problems within 1e-9 relative of the shortest.\n")
    print(table(summary))
    notes = [f"{m}: {s['skipped']} skipped (start = goal)" for m, s in summary.items() if s["skipped"]]
    notes += [f"{m}: {s['unsafe_smoothed']} smoothed curves not collision-free" for m, s in summary.items()
              if s["unsafe_smoothed"]]
    worst_below = min(s["below"] for s in summary.values())
    notes.append(f"smallest ratio seen over all stages: {worst_below:.2e} % (must be >= 0 up to rounding)")
    print("\n" + "\n".join(notes))
    print(f"\ntotal time {time.perf_counter() - t0:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps({"summary": summary, "rows": everything}, indent=1))
    if worst_below < -1e-6:  # a path shorter than the "shortest": a bug in one of the two
        print("ERROR: some path is shorter than the exact shortest path", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
