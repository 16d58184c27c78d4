"""
Grid A* speed against the peers a user would pick instead, in one process.

    python benchmarks/astar.py [--queries 20] [--repeat 3] [--big 4096]

Peers: pyastar2d (C++; diagonal cost 1, Chebyshev heuristic, cuts corners)
and tcod (C; a CustomGraph without corner cutting, integer costs 10000/14142).
Ours: A* with the paper's Euclidean heuristic, A* with the octile heuristic,
and jump point search (octile) -- all three octile-optimal, no corner cutting.

Maps: Moving AI 64room_005 (512x512), Paris_1_1024 (1024x1024), the longest
problems of their scenario files; a random 4096x4096 map of 20 % 4x4 blocks,
corner to corner. Time ratios are peer time / our fastest exact time, so
they are comparable across noisy runs; > 1 means we are faster.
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

from ompl_improved_astar import OccupancyGrid, astar
from ompl_improved_astar.io.scenarios import read_scenarios

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "movingai"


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
                t0 = time.perf_counter()
                cells, exp = run(s, g)
                best = min(best, time.perf_counter() - t0)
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
    base = min(r["total"] for r in rows if r["planner"].startswith("ours JPS"))
    opt = statistics.fmean(q[2] for q in queries) if all(q[2] is not None for q in queries) else None
    for r in rows:
        r["ratio"] = r["total"] / base
        r["optimal"] = opt
    return rows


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
    args = ap.parse_args()

    maps = [("64room_005 (512)", *movingai_queries("64room_005", args.queries)),
            ("Paris_1_1024 (1024)", *movingai_queries("Paris_1_1024", args.queries))]
    if args.big:
        maps.append((f"random {args.big}x{args.big} 20 % 4x4", *random_map(args.big)))
    table = []
    for name, occ, queries in maps:
        print(f"timing {name}: {len(queries)} queries x {args.repeat} ...", file=sys.stderr)
        table += bench_map(name, occ, queries, args.repeat)
    print()
    print("| map | planner | median ms/query | expansions/s | mean length | optimal | corner cuts | diagonal squeezes | time / ours JPS |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in table:
        eps = f"{r['exp_per_s'] / 1e6:.1f} M" if r["exp_per_s"] else "n/a"
        opt = f"{r['optimal']:.3f}" if r["optimal"] else "-"
        print(f"| {r['map']} | {r['planner']} | {r['median_ms']:.2f} | {eps} | {r['mean_length']:.3f} | {opt} | "
              f"{r['cut']} | {r['squeeze']} | {r['ratio']:.2f} |")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak RSS of this process: {rss:.0f} MiB (our A* workspace: about 10 bytes per cell, 14 with JPS)")


if __name__ == "__main__":
    main()
