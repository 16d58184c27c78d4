"""
Grid A* speed against the peers a user would pick instead, in one process.

    python benchmarks/astar.py [--queries 20] [--repeat 3] [--big 4096]

Peers: pyastar2d (C++; diagonal cost 1, Chebyshev heuristic, cuts corners)
and tcod (C; a CustomGraph without corner cutting, integer costs 10000/14142).
Ours: A* with the paper's Euclidean heuristic, A* with the octile heuristic,
jump point search with the Euclidean heuristic (the default search of
``plan()``, the ``plan`` / ``scenarios`` commands and the planners) and with
the octile heuristic -- all octile-optimal, no corner cutting.

Maps: the shared Moving AI maps of 512x512 and more (maze512-1-0, 64room_005,
Paris_1_1024), the longest problems of their scenario files; a random
4096x4096 map of 20 % 4x4 blocks, corner to corner. The column "time / ours
JPS" is a runner's total time over our JPS's (the default search's) total, so
it is comparable across noisy runs: > 1 means we are faster. ``--cpu`` times
with this thread's CPU time (for loaded machines).

The search's per-grid data is built once per thread and grid, before the
first query, and is not in the query times; its build time is printed below
the table: the workspace (a padded copy of the grid, g-values, parents) and
JPS's jump bits (the grid as bit rows and as bit columns, for the block
scanner).
Needs `pip install .[bench]` (pyastar2d, tcod).
"""

from __future__ import annotations

import argparse
import math
import resource
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from ompl_improved_astar import OccupancyGrid, _core, astar
from ompl_improved_astar.io.scenarios import read_scenarios

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "movingai"
CLOCK = time.perf_counter


def polyline_length(cells):
    d = np.diff(np.asarray(cells, dtype=float), axis=0)
    return float(np.sum(np.hypot(d[:, 0], d[:, 1])))


def corner_faults(occ, cells):
    """(moves past one blocked side cell, moves between two blocked side cells)."""
    cells = np.asarray(cells)
    steps = np.diff(cells, axis=0)
    diag = np.all(steps != 0, axis=1)
    a = occ[cells[:-1][diag, 1], cells[:-1][diag, 0] + steps[diag, 0]]
    b = occ[cells[:-1][diag, 1] + steps[diag, 1], cells[:-1][diag, 0]]
    return int(np.count_nonzero(a ^ b)), int(np.count_nonzero(a & b))


def ours(grid, heuristic, algorithm):
    def run(s, g):
        r = astar(grid, s, g, cells=True, heuristic=heuristic, algorithm=algorithm)
        return (r.cells if r.found else None), r.expansions
    return run


def pyastar2d_runner(occ):
    import pyastar2d

    weights = np.where(occ, np.inf, 1.0).astype(np.float32)

    def run(s, g):
        p = pyastar2d.astar_path(weights, (s[1], s[0]), (g[1], g[0]), allow_diagonal=True)
        return (None if p is None else p[:, ::-1]), None
    return run


def tcod_runner(occ):
    import tcod.path

    free = (~occ).astype(np.int32)
    rows, cols = occ.shape

    def side_free(dr, dc):
        # condition[r, c]: both side cells of the diagonal move (dr, dc) from (r, c) are free
        pad = np.pad(free, 1)
        a = pad[1 + dr: 1 + dr + rows, 1: 1 + cols]
        b = pad[1: 1 + rows, 1 + dc: 1 + dc + cols]
        return (a & b).astype(np.int8)

    graph = tcod.path.CustomGraph((rows, cols))
    graph.add_edges(edge_map=[[0, 1, 0], [1, 0, 1], [0, 1, 0]], cost=free * 10000)
    for dr in (-1, 1):
        for dc in (-1, 1):
            graph.add_edge((dr, dc), 14142, cost=free, condition=side_free(dr, dc))
    graph.set_heuristic(cardinal=10000, diagonal=14142)

    def run(s, g):
        pf = tcod.path.Pathfinder(graph)
        pf.add_root((s[1], s[0]))
        p = pf.path_to((g[1], g[0]))
        return (None if len(p) == 0 else p[:, ::-1]), None
    return run


def bench_map(name, occ, queries, repeat):
    grid = OccupancyGrid(occ)
    runners = [
        ("ours A* euclidean", ours(grid, "euclidean", "astar")),
        ("ours A* octile", ours(grid, "octile", "astar")),
        ("ours JPS euclidean (default)", ours(grid, "euclidean", "jps")),
        ("ours JPS octile", ours(grid, "octile", "jps")),
    ]
    try:
        runners.append(("pyastar2d", pyastar2d_runner(occ)))
    except ImportError:
        print("pyastar2d not installed: pip install .[bench]", file=sys.stderr)
    try:
        runners.append(("tcod (no corner cutting)", tcod_runner(occ)))
    except ImportError:
        print("tcod not installed: pip install .[bench]", file=sys.stderr)
    rows = []
    for label, run in runners:
        times, lengths, expansions, cut, squeeze = [], [], [], 0, 0
        for s, g, _opt in queries:
            best = math.inf
            for _ in range(repeat):
                t0 = CLOCK()
                cells, exp = run(s, g)
                best = min(best, CLOCK() - t0)
            times.append(best)
            if cells is None:
                lengths.append(math.inf)
                continue
            lengths.append(polyline_length(cells))
            c1, c2 = corner_faults(occ, cells)
            cut += c1
            squeeze += c2
            if exp is not None:
                expansions.append(exp / best)
        rows.append(dict(map=name, planner=label, median_ms=1e3 * statistics.median(times),
                         exp_per_s=statistics.median(expansions) if expansions else None,
                         mean_length=statistics.fmean(lengths), cut=cut, squeeze=squeeze,
                         total=sum(times)))
    base = next(r["total"] for r in rows if r["planner"].startswith("ours JPS euclidean"))
    opt = statistics.fmean(q[2] for q in queries) if all(q[2] is not None for q in queries) else None
    for r in rows:
        r["ratio"] = r["total"] / base
        r["optimal"] = opt
    return rows


def build_times(occ, repeat=5):
    """Median (workspace, jump bits) build times in ms of the compiled search for one grid."""
    u8 = np.ascontiguousarray(occ, dtype=np.uint8)
    ws, jb = [], []
    for _ in range(repeat):
        t0 = CLOCK()
        s = _core.AStarSearch(u8)
        t1 = CLOCK()
        s.prepare_jps()
        ws.append(t1 - t0)
        jb.append(CLOCK() - t1)
    return 1e3 * statistics.median(ws), 1e3 * statistics.median(jb)


def movingai_queries(stem, n):
    problems = read_scenarios(DATA / f"{stem}.map.scen")
    chosen = problems[-n:]  # the longest problems (files are in bucket order)
    occ = OccupancyGrid.from_movingai(DATA / f"{stem}.map").occupied
    return occ, [(p.start, p.goal, p.optimal_length) for p in chosen]


def random_map(n, seed=7):
    rng = np.random.default_rng(seed)
    coarse = rng.random((n // 4, n // 4)) < 0.2
    coarse[:2, :2] = coarse[-2:, -2:] = False
    occ = np.kron(coarse, np.ones((4, 4), dtype=bool))
    return occ, [((0, 0), (n - 1, n - 1), None)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--queries", type=int, default=20, help="problems per Moving AI map (the longest)")
    ap.add_argument("--repeat", type=int, default=3, help="timing repeats per query (best is kept)")
    ap.add_argument("--big", type=int, default=4096, help="side of the random map (0 to skip)")
    ap.add_argument("--cpu", action="store_true", help="thread CPU time instead of wall time (loaded machines)")
    args = ap.parse_args()
    if args.cpu:
        global CLOCK
        CLOCK = time.thread_time
    if not DATA.is_dir():
        ap.error(f"the shared Moving AI maps are not at {DATA} (the project's ../shared/data/movingai)")

    maps = [("maze512-1-0 (512)", *movingai_queries("maze512-1-0", args.queries)),
            ("64room_005 (512)", *movingai_queries("64room_005", args.queries)),
            ("Paris_1_1024 (1024)", *movingai_queries("Paris_1_1024", args.queries))]
    if args.big:
        maps.append((f"random {args.big}x{args.big} 20 % 4x4", *random_map(args.big)))
    table, builds = [], []
    for name, occ, queries in maps:
        print(f"timing {name}: {len(queries)} queries x {args.repeat} ...", file=sys.stderr)
        table += bench_map(name, occ, queries, args.repeat)
        builds.append((name, *build_times(occ)))
    print()
    print("| map | planner | median ms/query | expansions/s | mean length | optimal | corner cuts | diagonal squeezes | time / ours JPS |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in table:
        eps = f"{r['exp_per_s'] / 1e6:.1f} M" if r["exp_per_s"] else "n/a"
        opt = f"{r['optimal']:.3f}" if r["optimal"] else "-"
        print(f"| {r['map']} | {r['planner']} | {r['median_ms']:.2f} | {eps} | {r['mean_length']:.3f} | {opt} | "
              f"{r['cut']} | {r['squeeze']} | {r['ratio']:.2f} |")
    print("\n| map | build: search workspace ms | build: JPS jump bits ms |")
    print("|---|---:|---:|")
    for name, ws, jb in builds:
        print(f"| {name} | {ws:.2f} | {jb:.2f} |")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak RSS of this process: {rss:.0f} MiB (our A* workspace: about 10 bytes per cell; with JPS "
          "14 bytes and 2 bits)")
    print("clock:", "thread CPU time" if args.cpu else "wall time")


if __name__ == "__main__":
    main()
