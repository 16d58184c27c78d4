"""
The exact any-angle shortest path (``shortest_path``, method "mesh") against our
fastest exact grid search (JPS, octile heuristic), per shared Moving AI map.

    python benchmarks/exact_shortest.py [--spread 20] [--longest 10] [--repeat 3] [--maps a,b] [--cpu]
                                        [--reference N]

Maps: every shared Moving AI map (``../shared/data/movingai``). Problems per map:
``--spread`` scenario problems evenly spaced in optimal length plus the
``--longest`` longest ones. Each query runs ``--repeat`` times after one
warm-up, the minimum is kept; mesh and JPS run in the same process, one after
the other on the same problem. ``build ms`` is the construction of the navigation mesh with
landmarks (the one every query of a grid but the first uses; cached, not part of the query
times), ``plain ms`` that of the plain mesh the first query builds and uses.

Columns: ``mesh``/``jps`` median and max query ms; two ratios of mesh time to
JPS time: ``ratio`` = the median over the problems of each problem's mesh time /
JPS time (the typical problem), ``med ratio`` = the ratio of the two medians,
``mesh med`` / ``jps med`` (the stricter reading of the issue's target, as the
medians of the two searches' times need not come from the same problem); the
target is <= 2 on the 512^2 and 1024^2 maps for both, < 1: faster than the grid
search; ``len/opt8`` = the largest exact length / the scenario's optimal
8-connected length (<= 1: never longer than the grid optimum); ``== ref`` = problems (of the ``--reference`` shortest
per map, default 5) whose length equals the visibility-graph reference
(``method="visibility"``) to 1e-6; ``== taut`` = problems whose length equals
the taut mode (exact where the map has no obstacle islands, as maze512);
``lm gain`` = median over the problems of the compiled search's time without
landmarks (``NavMesh(landmarks=0)``) over its time with the default ones (both
called directly, same process).

``--cpu`` times with this thread's CPU time instead of wall time (loaded machines).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from ompl_improved_astar import _core
from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io.scenarios import read_scenarios
from ompl_improved_astar.search import astar
from ompl_improved_astar.shortest import navmesh, shortest_path
from ompl_improved_astar.taut import obstacle_islands, taut_prune

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"

CLOCK = time.perf_counter


def problems(name: str, spread: int, longest: int):
    grid = OccupancyGrid.from_movingai(DATA / f"{name}.map")
    scen = DATA / f"{name}.map.scen"
    if not scen.exists():
        scen = DATA / f"{name}-random-1.scen"
    ordered = sorted(read_scenarios(scen), key=lambda s: (s.optimal_length, s.index))
    ordered = [s for s in ordered if s.start != s.goal]
    step = max(1, len(ordered) // max(spread, 1))
    picked = ordered[::step][:spread] + ordered[-longest:] if longest else ordered[::step][:spread]
    seen, out = set(), []
    for s in picked:
        if s.index not in seen:
            seen.add(s.index)
            out.append(s)
    return grid, out


def best_time(fn, repeat: int):
    best, value = float("inf"), None
    for _ in range(repeat):
        t0 = CLOCK()
        value = fn()
        best = min(best, CLOCK() - t0)
    return best, value


def run_map(name: str, spread: int, longest: int, repeat: int, n_ref: int) -> dict:
    grid, probs = problems(name, spread, longest)
    build, mesh = best_time(lambda: _core.NavMesh(grid.occupied_u8), repeat)
    build0, _ = best_time(lambda: _core.NavMesh(grid.occupied_u8, landmarks=0), repeat)
    navmesh(grid)  # the first query's plain mesh,
    navmesh(grid)  # then the cached landmark mesh every query below uses
    shortest_path(grid, probs[0].start, probs[0].goal, cells=True)  # warm-up
    astar(grid, probs[0].start, probs[0].goal, cells=True, algorithm="jps", heuristic="octile")
    checker = GridSegmentChecker(grid)
    no_islands = len(obstacle_islands(grid)) == 0
    plain = _core.NavMesh(grid.occupied_u8, landmarks=0)
    t_mesh, t_jps, ratios, over, n_taut, n_taut_eq, gains = [], [], [], [], 0, 0, []
    for sc in probs:
        tm, r = best_time(lambda: shortest_path(grid, sc.start, sc.goal, cells=True), repeat)
        tj, a = best_time(
            lambda: astar(grid, sc.start, sc.goal, cells=True, algorithm="jps", heuristic="octile"), repeat
        )
        if not (r.found and a.found):
            raise SystemExit(f"{name} problem {sc.index}: mesh found={r.found}, JPS found={a.found}")
        if not checker.many(r.path[:-1], r.path[1:]).all():
            raise SystemExit(f"{name} problem {sc.index}: the exact path collides")
        ends = [float(v) + 0.5 for v in (*sc.start, *sc.goal)]
        t_lm, _ = best_time(lambda: mesh.shortest_path(*ends), repeat)
        t_0, _ = best_time(lambda: plain.shortest_path(*ends), repeat)
        gains.append(t_0 / t_lm)
        t_mesh.append(tm)
        t_jps.append(tj)
        ratios.append(tm / tj)
        over.append(r.length / sc.optimal_length)
        if no_islands:
            t = taut_prune(a.path, checker)
            n_taut += 1
            n_taut_eq += abs(t.length - r.length) <= 1e-6
    n_eq = 0
    refs = sorted(probs, key=lambda s: s.optimal_length)[:n_ref]
    for sc in refs:
        ref = shortest_path(grid, sc.start, sc.goal, cells=True, method="visibility")
        r = shortest_path(grid, sc.start, sc.goal, cells=True)
        n_eq += abs(ref.length - r.length) <= 1e-6
    return dict(map=name, n=len(probs), polygons=mesh.polygons, corners=mesh.corners, build_ms=1e3 * build, plain_ms=1e3 * build0,
                mesh_med=1e3 * statistics.median(t_mesh), mesh_max=1e3 * max(t_mesh),
                jps_med=1e3 * statistics.median(t_jps), jps_max=1e3 * max(t_jps),
                ratio=statistics.median(ratios), len_opt8=(statistics.mean(over), max(over)), ref=f"{n_eq}/{len(refs)}",
                taut=f"{n_taut_eq}/{n_taut}" if n_taut else "-", lm_gain=statistics.median(gains))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--spread", type=int, default=20, help="problems evenly spaced in length (default 20)")
    ap.add_argument("--longest", type=int, default=10, help="plus the longest problems (default 10)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per query, the minimum is kept (default 3)")
    ap.add_argument("--maps", default=None, help="comma-separated map names (default: all shared maps)")
    ap.add_argument("--reference", type=int, default=5,
                    help="compare the N shortest problems per map with method='visibility' (default 5)")
    ap.add_argument("--cpu", action="store_true", help="thread CPU time instead of wall time (loaded machines)")
    args = ap.parse_args(argv)
    if args.cpu:
        global CLOCK
        CLOCK = time.thread_time
    names = args.maps.split(",") if args.maps else sorted(p.stem for p in DATA.glob("*.map"))
    header = (f"{'map':<18} {'n':>3} {'polygons':>8} {'corners':>7} {'build ms':>8} {'plain ms':>8} {'mesh med':>8} {'mesh max':>8} "
              f"{'jps med':>8} {'jps max':>8} {'ratio':>6} {'med ratio':>9} {'len/opt8':>13} {'== ref':>6} {'== taut':>7} {'lm gain':>7}")
    print(header)
    print("-" * len(header))
    for name in names:
        r = run_map(name, args.spread, args.longest, args.repeat, args.reference)
        print(f"{r['map']:<18} {r['n']:>3} {r['polygons']:>8} {r['corners']:>7} {r['build_ms']:>8.2f} {r['plain_ms']:>8.2f} "
              f"{r['mesh_med']:>8.3f} {r['mesh_max']:>8.2f} {r['jps_med']:>8.3f} {r['jps_max']:>8.2f} "
              f"{r['ratio']:>6.2f} {r['mesh_med'] / r['jps_med']:>9.2f} {r['len_opt8'][0]:>6.4f} {r['len_opt8'][1]:>6.4f} {r['ref']:>6} {r['taut']:>7} "
              f"{r['lm_gain']:>7.2f}",
              flush=True)


if __name__ == "__main__":
    main()
