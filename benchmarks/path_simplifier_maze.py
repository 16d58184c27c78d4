"""
PathSimplifier(si) with only the user's validity checker, against OMPL's
``simplifyMax``, on RRTConnect paths through generated perfect mazes (OMPL's
maze demo: a pixel lookup as the state validity checker, OMPL's
DiscreteMotionValidator at its default resolution). Issue 11, item 13.

For each maze size, ``--paths`` RRTConnect paths; each is simplified on a copy
by ``og.PathSimplifier(si).simplifyMax`` and by our
``PathSimplifier(si).simplify``. Printed per size: median lengths (OMPL's over
its valid results only), how many of OMPL's results fail ``path.check()``,
total times and their ratio, and on how many paths ours is not longer (than
that independent simplifyMax run: ours runs simplifyMax on its own copy first,
and OMPL's shortcuts are random).

Run from the project root::

    python benchmarks/path_simplifier_maze.py [--rooms 8 10] [--paths 10]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from ompl import geometric as og
from ompl import util as ou

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from test_path_simplifier import _pixel_setup, perfect_maze  # noqa: E402

from ompl_improved_astar.geometric.path_simplifier import PathSimplifier  # noqa: E402


def run(rooms: int, n_paths: int, budget: float) -> str:
    ss = _pixel_setup(perfect_maze(n=rooms))
    si = ss.getSpaceInformation()
    rows = []
    for _ in range(n_paths):
        ss.clear()
        ss.setPlanner(og.RRTConnect(si))
        if not (ss.solve(budget) and ss.haveExactSolutionPath()):
            continue
        raw = og.PathGeometric(ss.getSolutionPath())
        a = og.PathGeometric(raw)
        t0 = time.perf_counter()
        og.PathSimplifier(si).simplifyMax(a)
        ta = time.perf_counter() - t0
        b = og.PathGeometric(raw)
        t0 = time.perf_counter()
        PathSimplifier(si).simplify(b)
        tb = time.perf_counter() - t0
        rows.append((raw.length(), a.length(), a.check(), ta, b.length(), b.check(), tb))
    if not rows:
        return f"| {rooms}x{rooms} | no RRTConnect path in {budget} s |"
    r = np.array(rows, dtype=float)
    ok = r[:, 2] > 0
    not_longer = int((r[ok, 4] <= r[ok, 1] + 1e-9).sum())
    return (
        f"| {rooms}x{rooms} ({rooms * 40} px) | {len(r)} | {np.median(r[:, 0]):.1f} | "
        f"{np.median(r[ok, 1]):.1f} | {int((~ok).sum())} | {r[:, 3].sum() * 1e3:.0f} | "
        f"{np.median(r[:, 4]):.1f} | {int((r[:, 5] == 0).sum())} | {r[:, 6].sum() * 1e3:.0f} | "
        f"{r[:, 6].sum() / r[:, 3].sum():.2f} | {not_longer}/{int(ok.sum())} |"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rooms", type=int, nargs="+", default=[8, 10])
    ap.add_argument("--paths", type=int, default=10)
    ap.add_argument("--time", type=float, default=10.0, help="RRTConnect budget per path, s")
    args = ap.parse_args(argv)
    ou.setLogLevel(ou.LOG_NONE)
    print("| maze | paths | raw median | simplifyMax median | simplifyMax invalid | "
          "simplifyMax total ms | ours median | ours invalid | ours total ms | time ratio | "
          "ours <= simplifyMax |")  # fmt: skip
    print("|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    for rooms in args.rooms:
        print(run(rooms, args.paths, args.time), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
