"""
Improved A* over the Moving AI scenarios: per map, the mean length and
inflection-point reduction of the improved path over the 8-connected A*
path (the paper's Table 1 measures, on standard benchmark maps), and a
collision check of every path of every stage.

Collision checks, two of them:

* ``core``: the library's exact grid line of sight (``GridSegmentChecker.many``);
* ``reference``: the independent shapely model of tests/reference.py, run on
  small local crops of the grid (each path is cut into pieces whose bounding
  box spans at most a few cells, so large maps stay cheap), with the core's
  documented 1e-9-cell tolerance.

Also times the paper's one-way pruning on the 1024x1024 map: the compiled
``GridSegmentChecker.prune`` against the plain Python loop of
``simplify.prune_indices`` over the same checker.

Run from the project root::

    python benchmarks/improved_movingai.py            # markdown table on stdout
    python benchmarks/improved_movingai.py --json out.json

Strides (every n-th problem): 1 for the small maps (all problems), larger for
the big ones; override with ``--stride MAP=N``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from shapely.geometry import LineString, Point
from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from reference import ReferenceWorld  # noqa: E402  (tests/reference.py, shapely)

from ompl_improved_astar.checkers import GridSegmentChecker  # noqa: E402
from ompl_improved_astar.grid import OccupancyGrid  # noqa: E402
from ompl_improved_astar.io import PAPER_QUERY, bundled_map_path, load_movingai  # noqa: E402
from ompl_improved_astar.io.scenarios import read_scenarios, scenario_map_path  # noqa: E402
from ompl_improved_astar.pipeline import plan_cells  # noqa: E402
from ompl_improved_astar.search import astar  # noqa: E402
from ompl_improved_astar.simplify import PRUNE_BATCH, bisect, prune_loop  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "movingai"
STRIDES = {  # every n-th problem
    "arena.map.scen": 1,
    "random-32-32-20-random-1.scen": 1,
    "random-64-64-20-random-1.scen": 1,
    "64room_005.map.scen": 20,
    "Paris_1_256.map.scen": 10,
    "Paris_1_1024.map.scen": 40,
    "maze512-1-0.map.scen": 250,
}
#: the (slow) independent reference check runs on every n-th of the selected problems
REFERENCE_STRIDES = {"64room_005.map.scen": 4, "Paris_1_256.map.scen": 2, "Paris_1_1024.map.scen": 4,
                     "maze512-1-0.map.scen": 7}
TOL = 1e-8  # cells: see tests/test_simplify.py (the core snaps coordinates within 1e-9 separately)
CROP = 6  # cells: max bounding-box side of one reference-checked piece


def _tolerant_free(world: ReferenceWorld, p, q) -> bool:
    if world.segment_free(p, q):
        return True
    geom = Point(p) if np.array_equal(p, q) else LineString([p, q])
    if any(geom.distance(Point(c)) <= TOL for c in world.pinch):
        return False
    inside = geom.intersection(world.union)
    for part in getattr(inside, "geoms", [inside]):
        if part.is_empty:
            continue
        pts = [part] if part.geom_type == "Point" else [part.interpolate(t, normalized=True) for t in np.linspace(0, 1, 65)]
        if max(world.union.boundary.distance(x) for x in pts) > TOL:
            return False
    return True


def reference_path_free(occ: np.ndarray, units: np.ndarray) -> bool:
    """Independent check of a polyline (cell units) on local crops of the grid."""
    # cut long segments into pieces of at most CROP/2 cells
    pts = [units[0]]
    for a, b in zip(units[:-1], units[1:]):
        n = max(1, int(math.ceil(np.max(np.abs(b - a)) / (CROP / 2))))
        for j in range(1, n + 1):
            pts.append(b if j == n else a + (b - a) * (j / n))
    pts = np.array(pts)
    rows, cols = occ.shape
    i = 0
    while i < len(pts) - 1:
        # grow a chunk of consecutive segments while its bounding box stays small
        j = i + 1
        lo, hi = np.minimum(pts[i], pts[j]), np.maximum(pts[i], pts[j])
        while j + 1 < len(pts):
            lo2, hi2 = np.minimum(lo, pts[j + 1]), np.maximum(hi, pts[j + 1])
            if np.max(hi2 - lo2) > CROP:
                break
            lo, hi, j = lo2, hi2, j + 1
        c0, r0 = int(math.floor(lo[0])) - 2, int(math.floor(lo[1])) - 2
        c1, r1 = int(math.floor(hi[0])) + 3, int(math.floor(hi[1])) + 3
        crop = np.ones((r1 - r0, c1 - c0), dtype=bool)  # outside the grid = obstacle
        rr0, rr1, cc0, cc1 = max(r0, 0), min(r1, rows), max(c0, 0), min(c1, cols)
        if rr1 > rr0 and cc1 > cc0:
            crop[rr0 - r0 : rr1 - r0, cc0 - c0 : cc1 - c0] = occ[rr0:rr1, cc0:cc1]
        world = ReferenceWorld(crop)
        off = np.array([c0, r0], dtype=np.float64)
        for k in range(i, j):
            if not _tolerant_free(world, pts[k] - off, pts[k + 1] - off):
                return False
        i = j
    return True


def run_map(scen: Path, stride: int, reference: bool, ref_stride: int = 1) -> dict:
    problems = read_scenarios(scen)[::stride]
    grid = load_movingai(scenario_map_path(scen, problems[0]))
    checker = GridSegmentChecker(grid)
    acc = {k: [] for k in ("len_a", "len_i", "len_s", "red_len", "red_inf", "red_len_s", "inf_a", "inf_i",
                           "t_a", "t_i", "t_s", "rounds", "repairs")}
    n_found = n_opt_ok = fallbacks = core_bad = ref_bad = ref_checked = 0
    for n, sc in enumerate(tqdm(problems, desc=scen.name, file=sys.stderr, leave=False)):
        r = plan_cells(grid, sc.start, sc.goal, checker=checker)
        if not r.found:
            continue
        n_found += 1
        n_opt_ok += abs(r.stages["astar"].extras["cost"] - sc.optimal_length) < 1e-4
        a, i, s = (r.stages[k] for k in ("astar", "improved", "smoothed"))
        acc["len_a"].append(a.metrics["length"])
        acc["len_i"].append(i.metrics["length"])
        acc["len_s"].append(s.metrics["length"])
        acc["inf_a"].append(a.metrics["inflection_points"])
        acc["inf_i"].append(i.metrics["inflection_points"])
        acc["red_len"].append(r.reduction["length_pct"])
        acc["red_inf"].append(r.reduction["inflection_points_pct"])
        acc["red_len_s"].append(r.reduction["smoothed_length_pct"])
        acc["t_a"].append(a.time_s)
        acc["t_i"].append(i.time_s)
        acc["t_s"].append(s.time_s)
        acc["rounds"].append(i.extras["rounds"])
        acc["repairs"].append(s.extras["repairs"])
        fallbacks += bool(s.extras["fallback"])
        for st in (a, i, s):
            P = st.points
            start_ok = np.array_equal(P[0], grid.cell_to_world(sc.start)) and np.array_equal(P[-1], grid.cell_to_world(sc.goal))
            if not start_ok or not checker.many(P[:-1], P[1:]).all():
                core_bad += 1
            if reference and n % ref_stride == 0:
                ref_checked += 1
                if not reference_path_free(grid.occupied, grid.world_to_grid_units(P)):
                    ref_bad += 1
    mean = {k: (float(np.mean(v)) if v else None) for k, v in acc.items()}
    return dict(
        map=grid.name, size=f"{grid.cols}x{grid.rows}", stride=stride, problems=len(problems), found=n_found,
        astar_optimal=n_opt_ok, fallbacks=fallbacks, core_colliding=core_bad, reference_checked=ref_checked,
        reference_colliding=ref_bad, mean=mean,
        turns_a_total=int(np.sum(acc["inf_a"])), turns_i_total=int(np.sum(acc["inf_i"])),
        len_a_total=float(np.sum(acc["len_a"])), len_i_total=float(np.sum(acc["len_i"])),
    )


def prune_timing(n_problems: int = 20) -> dict:
    scen = DATA / "Paris_1_1024.map.scen"
    problems = read_scenarios(scen)
    problems = sorted(problems, key=lambda s: -s.optimal_length)[:n_problems]  # the longest ones
    grid = load_movingai(scenario_map_path(scen, problems[0]))
    ch = GridSegmentChecker(grid)
    class ManyOnly:  # the checker without its compiled prune: the batched Python loop
        def __call__(self, p, q):
            return ch(p, q)

        def many(self, P, Q):
            return ch.many(P, Q)

    fast, slow, batched, npts, same = [], [], [], [], 0
    for sc in problems:
        res = astar(grid, sc.start, sc.goal, cells=True)
        dense = bisect(res.path, 2)
        npts.append(len(dense))
        t0 = time.perf_counter()
        a = ch.prune(dense)
        fast.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        b = prune_loop(dense, lambda p, q: ch(p, q))
        slow.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        c = prune_loop(dense, ManyOnly())
        batched.append(time.perf_counter() - t0)
        same += list(a) == list(b) == list(c)
    return dict(problems=len(problems), mean_points=float(np.mean(npts)), compiled_ms=1e3 * float(np.mean(fast)),
                python_ms=1e3 * float(np.mean(slow)), batched_ms=1e3 * float(np.mean(batched)), identical=same)


def euclidean_shortest(grid: OccupancyGrid, start, goal) -> float:
    """
    Length of the exact any-angle shortest path (visibility graph over the
    obstacles' convex corners, exact line of sight, Dijkstra): the floor no
    grid-path post-processing can beat. Small maps only (O(corners^2) checks).
    """
    import heapq

    occ = np.pad(grid.occupied, 1, constant_values=True)
    # lattice points (c, r) with exactly one of their four cells blocked: convex obstacle corners
    quad = occ[:-1, :-1].astype(int) + occ[1:, :-1] + occ[:-1, 1:] + occ[1:, 1:]
    rs, cs = np.nonzero(quad == 1)
    corners = grid.grid_units_to_world(np.c_[cs, rs].astype(float))  # padded index == lattice coordinate
    nodes = np.vstack([np.asarray(start, float), np.asarray(goal, float), corners])
    ch = GridSegmentChecker(grid)
    n = len(nodes)
    dist = np.full(n, np.inf)
    dist[0] = 0.0
    heap, done = [(0.0, 0)], np.zeros(n, bool)
    while heap:
        d, i = heapq.heappop(heap)
        if done[i]:
            continue
        done[i] = True
        if i == 1:
            return d
        todo = np.nonzero(~done)[0]
        free = ch.many(np.repeat(nodes[i : i + 1], len(todo), axis=0), nodes[todo])
        for j in todo[free]:
            nd = d + float(np.hypot(*(nodes[j] - nodes[i])))
            if nd < dist[j]:
                dist[j] = nd
                heapq.heappush(heap, (nd, j))
    return math.inf


def markdown(rows: list[dict], timing: dict | None) -> str:
    out = [
        "| map | size | problems (stride) | found | A* = optimum | mean A* length | mean improved length "
        "| length reduction (mean of per-problem %) | total length reduction | inflection reduction (mean %) "
        "| turns A* -> improved (total) | smoothed length reduction | B-spline fallbacks | colliding paths (core / reference) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        m = r["mean"]
        tot = 100.0 * (r["len_a_total"] - r["len_i_total"]) / r["len_a_total"] if r["len_a_total"] else 0.0
        out.append(
            f"| {r['map']} | {r['size']} | {r['problems']} (1/{r['stride']}) | {r['found']} | {r['astar_optimal']} "
            f"| {m['len_a']:.2f} | {m['len_i']:.2f} | {m['red_len']:.2f} % | {tot:.2f} % | {m['red_inf']:.1f} % "
            f"| {r['turns_a_total']} -> {r['turns_i_total']} | {m['red_len_s']:.2f} % | {r['fallbacks']} "
            f"| {r['core_colliding']} of {3 * r['found']} / {r['reference_colliding']} of {r['reference_checked']} |"
        )
    if timing:
        out += [
            "",
            f"Pruning timing, Paris_1_1024.map, the {timing['problems']} longest problems, A* path bisected (k=2), "
            f"mean {timing['mean_points']:.0f} points: compiled `GridSegmentChecker.prune` {timing['compiled_ms']:.2f} ms, "
            f"Python loop over the same checker {timing['python_ms']:.1f} ms (one call per test), "
            f"batched Python loop ({PRUNE_BATCH} tests per `many` call) {timing['batched_ms']:.1f} ms per one-way prune; "
            f"identical kept indices in {timing['identical']}/{timing['problems']}.",
        ]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--stride", action="append", default=[], metavar="SCEN=N")
    ap.add_argument("--no-reference", action="store_true", help="skip the independent shapely check")
    ap.add_argument("--no-timing", action="store_true")
    ap.add_argument("--only", action="append", default=[], metavar="SCEN", help="run only these .scen files")
    ap.add_argument("--json", type=Path, help="also write the raw numbers here")
    args = ap.parse_args(argv)
    strides = dict(STRIDES)
    for s in args.stride:
        k, v = s.split("=")
        strides[k] = int(v)
    rows = []
    t0 = time.perf_counter()
    for scen, stride in strides.items():
        if args.only and scen not in args.only:
            continue
        path = args.data / scen
        if not path.exists():
            print(f"skip {path} (missing)", file=sys.stderr)
            continue
        rows.append(run_map(path, stride, not args.no_reference, REFERENCE_STRIDES.get(scen, 1)))
    timing = None if args.no_timing else prune_timing()
    if not args.only:
        g = load_movingai(bundled_map_path())
        (sx, sy), (gx, gy) = PAPER_QUERY
        sys.stdout.write(f"paper40.map exact any-angle shortest path ({sx}, {sy}) -> ({gx}, {gy}): "
                         f"{euclidean_shortest(g, *PAPER_QUERY):.3f} m\n\n")
    sys.stdout.write(markdown(rows, timing))
    sys.stdout.write(f"\n(total {time.perf_counter() - t0:.0f} s)\n")
    if args.json:
        args.json.write_text(json.dumps(dict(maps=rows, prune_timing=timing), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
