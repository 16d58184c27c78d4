"""
Length against time: our methods and a peer library's any-angle and sampling
planners on the same problems, in the same run. For each problem the exact
any-angle optimum (``shortest.shortest_path``) is the yardstick:

    ratio = path length / optimum

Ours (``pipeline.plan`` from the scenario's cell centres; time = the whole
call's stages: the grid A* plus the stage): paper (the paper's pruning),
repeat (pruning until no gain), taut (the path pulled taut), smoothed (the
B-spline after the paper's pruning; time A* + pruning + B-spline), exact
(``shortest_path``, the optimum itself; its time is the whole call).

Peers, from python-motion-planning (``pip install ".[peers]"``), on the same
occupancy (its ``Grid`` with the cells of ours; times of ``plan()`` only, the
map and planner built before the clock starts, after one warm-up run that
compiles its numba kernels):

* Theta*, Lazy Theta*: any-angle A* whose vertices are cell centres; line of
  sight by a Bresenham walk over cells (one cell per step of the major axis)
  and no diagonal step beside an obstacle. Its paths cannot bend at obstacle
  corners, and its line of sight skips cells a segment clips, so a path may
  cross a blocked corner under our exact blocked set.
* RRT*: continuous samples, each edge checked by the same Bresenham walk
  between the *rounded* cells of its ends; run for ``--rrt-time`` seconds
  per problem (the library's default stops at the first solution), seeded.

The peers are pure Python (numba for the line of sight): Theta* takes
minutes on long 512x512 problems, so each peer run is stopped after
``--peer-time`` seconds (a SIGALRM inside its Python loop) and counted as
"timed out"; its time then enters the median as the budget.

Every peer path is validated with our exact checker (``GridSegmentChecker``:
the interior of the obstacle union and diagonal pinch points are blocked,
touching is free). Ratios are over the valid paths; the "invalid" count is
the paths that cross a blocked cell or pinch point (they may even be shorter
than the optimum).

Run from the project root (the peers must be installed)::

    python benchmarks/peers_length.py                     # markdown table on stdout
    python benchmarks/peers_length.py --problems 10 --maps arena Paris_1_256
"""

from __future__ import annotations

import argparse
import math
import random
import shlex
import signal
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from near_shortest import MAPS, problems
from tqdm import tqdm

from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.shortest import shortest_path

DEFAULT_MAPS = ("arena", "random-64-64-20", "Paris_1_256", "64room_005", "maze512-1-0")
OURS = ("paper", "repeat", "taut", "smoothed", "exact")
PEERS = ("Theta*", "Lazy Theta*", "RRT*")
#: python-motion-planning class of each peer
PEER_CLASSES = {"Theta*": "ThetaStar", "Lazy Theta*": "LazyThetaStar", "RRT*": "RRTStar"}


def _pmp() -> Any:
    try:
        import python_motion_planning as pmp
    except ImportError:
        sys.exit('peers_length.py needs python-motion-planning: pip install ".[peers]"')
    return pmp


def peer_map(pmp: Any, grid: OccupancyGrid) -> Any:
    """python-motion-planning's Grid of the same cells (its type map is indexed [x, y] = [col, row])."""
    (x0, y0), (x1, y1) = grid.bounds
    types = np.where(grid.occupied.T, pmp.TYPES.OBSTACLE, pmp.TYPES.FREE).astype(np.int8)
    return pmp.Grid(bounds=[[x0, x1], [y0, y1]], resolution=grid.resolution, type_map=types)


class PeerTimeout(Exception):
    """A peer ran past --peer-time."""


def _alarm(signum: int, frame: Any) -> None:
    raise PeerTimeout


def run_peer(pmp: Any, name: str, pmap: Any, s: tuple[int, int], g: tuple[int, int], rrt_time: float,
             seed: int, limit: float = math.inf) -> tuple[np.ndarray | None, float]:
    """(world path or None, seconds) of one peer on one problem; PeerTimeout after ``limit`` seconds."""
    cls = getattr(pmp, PEER_CLASSES[name])
    kwargs: dict[str, Any] = {}
    deadline = [math.inf]
    if name == "RRT*":
        def stop(step: int, first: int | None, max_step: int) -> bool:
            return time.perf_counter() > deadline[0] or step >= max_step

        kwargs = dict(stop_func=stop, max_sample_step=10**9)
        random.seed(seed)
        np.random.seed(seed)
    planner = cls(map_=pmap, start=s, goal=g, **kwargs)
    old = signal.signal(signal.SIGALRM, _alarm)
    if math.isfinite(limit):
        signal.setitimer(signal.ITIMER_REAL, limit + (rrt_time if name == "RRT*" else 0.0))
    try:
        t0 = time.perf_counter()
        deadline[0] = t0 + rrt_time
        path, info = planner.plan()
        dt = time.perf_counter() - t0
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)
    if not info.get("success") or not path:
        return None, dt
    return np.asarray(pmap.path_map_to_world(path), dtype=np.float64), dt


def ours(grid: OccupancyGrid, s: tuple[int, int], g: tuple[int, int],
         checker: GridSegmentChecker) -> dict[str, tuple[float, float]]:
    """{method: (length m, seconds)} of our methods on one problem (cell centres)."""
    p = plan(grid, s, g, cells=True, pruning="paper", checker=checker)
    r = plan(grid, s, g, cells=True, pruning="repeat", smoothing=False, checker=checker)
    t = plan(grid, s, g, cells=True, pruning="taut", smoothing=False, checker=checker)
    ex = shortest_path(grid, s, g, cells=True)

    def total(res: Any, *names: str) -> float:
        return sum(res.stages[n].time_s for n in names)

    return {
        "paper": (p.stages["improved"].metrics["length"], total(p, "astar", "improved")),
        "repeat": (r.stages["improved"].metrics["length"], total(r, "astar", "improved")),
        "taut": (t.stages["improved"].metrics["length"], total(t, "astar", "improved")),
        "smoothed": (p.stages["smoothed"].metrics["length"], total(p, "astar", "improved", "smoothed")),
        "exact": (ex.length, ex.time_s),
    }


def valid(checker: GridSegmentChecker, path: np.ndarray, start: np.ndarray, goal: np.ndarray) -> bool:
    """Every segment free under our exact blocked set, and the path joins start to goal."""
    ends = np.allclose(path[0], start) and np.allclose(path[-1], goal)
    return bool(ends and checker.many(path[:-1], path[1:]).all())


def _cells(grid: OccupancyGrid, p: np.ndarray) -> tuple[int, int]:
    c = grid.world_to_cell(p)
    return int(c[0]), int(c[1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", nargs="+", choices=list(MAPS), default=list(DEFAULT_MAPS))
    ap.add_argument("--problems", type=int, default=6, metavar="N",
                    help="problems per map, spread evenly over its scenario file (default %(default)s)")
    ap.add_argument("--peers", nargs="+", choices=PEERS, default=list(PEERS))
    ap.add_argument("--rrt-time", type=float, default=1.0, metavar="S", help="RRT* seconds per problem")
    ap.add_argument("--peer-time", type=float, default=20.0, metavar="S",
                    help="stop a peer run after S seconds (default %(default)s; counted as timed out)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    pmp = _pmp()
    print("command: " + " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]))
    print(f"python-motion-planning {getattr(pmp, '__version__', '')}".rstrip() + f"; {args.problems} problems "
          f"per map spread over its scenarios; RRT* {args.rrt_time:g} s per problem; peers stopped after "
          f"{args.peer_time:g} s\n")
    methods = [*OURS, *args.peers]
    # ratios[method][map] = [ratio of each valid path], times likewise; invalid / missing counts per method
    ratios: dict[str, dict[str, list[float]]] = {m: {} for m in methods}
    times: dict[str, dict[str, list[float]]] = {m: {} for m in methods}
    invalid = {m: 0 for m in methods}
    missing = {m: 0 for m in methods}
    timeouts = {m: 0 for m in methods}
    late: dict[str, dict[str, int]] = {m: {} for m in methods}  # timeouts per method and map
    below = {m: math.inf for m in methods}
    counts: dict[str, int] = {}
    warm = False
    t_all = time.perf_counter()
    for name in args.maps:
        grid, queries = problems(name, count=args.problems)
        checker = GridSegmentChecker(grid)
        pmap = peer_map(pmp, grid)
        if not warm:  # numba compiles the peers' kernels on their first call: keep that out of the clock
            s0, g0 = _cells(grid, queries[0][0]), _cells(grid, queries[0][1])
            for peer in args.peers:
                run_peer(pmp, peer, pmap, s0, g0, 0.05, args.seed)
            warm = True
        counts[name] = 0
        for m in methods:
            ratios[m][name], times[m][name] = [], []
            late[m][name] = 0
        for i, (sw, gw) in enumerate(tqdm(queries, desc=name, file=sys.stderr, leave=False)):
            s, g = _cells(grid, sw), _cells(grid, gw)
            if s == g:
                continue
            counts[name] += 1
            res = ours(grid, s, g, checker)
            opt = res["exact"][0]
            results: dict[str, tuple[np.ndarray | None, float, float]] = {}
            for m, (length, dt) in res.items():
                results[m] = (None, length, dt)
            for peer in args.peers:
                try:
                    path, dt = run_peer(pmp, peer, pmap, s, g, args.rrt_time, args.seed + i, args.peer_time)
                except PeerTimeout:
                    timeouts[peer] += 1
                    late[peer][name] += 1
                    times[peer][name].append(args.peer_time)
                    continue
                length = math.nan if path is None else float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
                results[peer] = (path, length, dt)
            for m, (path, length, dt) in results.items():
                times[m][name].append(dt)
                if not math.isfinite(length):
                    missing[m] += 1
                    continue
                if path is not None and not valid(checker, path, sw, gw):
                    invalid[m] += 1
                    below[m] = min(below[m], length / opt)
                    continue
                ratios[m][name].append(length / opt)
    print(table(methods, args.maps, counts, ratios, times, invalid, missing, timeouts, late, args.peer_time))
    notes = [f"{m}: {invalid[m]} invalid under the exact blocked set (shortest of them {below[m]:.4f} x the optimum)"
             for m in methods if invalid[m]]
    notes += [f"{m}: no path on {missing[m]} problems" for m in methods if missing[m]]
    notes += [f"{m}: timed out on {timeouts[m]} problems" for m in methods if timeouts[m]]
    worst = min(min(v, default=math.inf) for m in OURS for v in ratios[m].values())
    notes.append(f"smallest ratio of our paths: {worst:.12f} (must be >= 1 up to rounding)")
    print("\n" + "\n".join(notes))
    print(f"\ntotal time {time.perf_counter() - t_all:.1f} s")
    return 1 if worst < 1 - 1e-9 else 0


def table(methods: list[str], maps: list[str], counts: dict[str, int], ratios: dict, times: dict,
          invalid: dict[str, int], missing: dict[str, int], timeouts: dict[str, int],
          late: dict[str, dict[str, int]], budget: float) -> str:
    """
    Rows: methods; per map: length / optimum mean (max) over the valid paths,
    [valid paths / problems] when some are missing, and the median time
    (a timed-out run counts as the budget; "> budget" when most timed out).
    """
    fmt: Callable[[float], str] = lambda t: f"{t * 1e3:.3g} ms" if t < 1 else f"{t:.3g} s"  # noqa: E731
    head = ["method"] + [f"{m} ({counts[m]})" for m in maps] + ["invalid / no path / timed out"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for meth in methods:
        cells = [meth]
        for m in maps:
            r, t = ratios[meth][m], times[meth][m]
            ratio = f"{np.mean(r):.4f} ({np.max(r):.4f})" if r else "-"
            if len(r) < counts[m]:
                ratio += f" [{len(r)}/{counts[m]}]"
            median = f"> {fmt(budget)}" if 2 * late[meth][m] > len(t) else fmt(float(np.median(t)))
            cells.append(f"{ratio}, {median}" if t else "-")
        cells.append(f"{invalid[meth]} / {missing[meth]} / {timeouts[meth]}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
