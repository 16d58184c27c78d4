"""
benchmarks/collision.py
-----------------------

Microseconds per segment check: the FCL swept disc (``FclSegmentChecker``,
radius 0 and > 0; one call per segment, and batched: ``many``, i.e.
``FclWorld.segments_free_xy`` with its broad phase) against the grid's exact
line of sight (``GridSegmentChecker``), on the same segments and maps, plus the
FCL world's size and build time. "tiny" segments (<= 1 cell) are like the
chords of a smoothed curve. Prints Markdown tables (re-runnable; timings are the
best of ``--repeat`` runs).

    python benchmarks/collision.py
    python benchmarks/collision.py --maps arena.map --segments 2000 --repeat 3
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ompl_improved_astar import GridSegmentChecker, OccupancyGrid
from ompl_improved_astar.fcl import FclSegmentChecker, FclWorld

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "movingai"
MAPS = ("64room_005.map", "Paris_1_1024.map", "maze512-1-0.map")


def segments(grid: OccupancyGrid, n: int, max_len: float | None, rng):
    """n segments between free cell centres; at most max_len cells long (None: any length)."""
    free = np.argwhere(~grid.occupied)[:, ::-1]
    a = free[rng.integers(len(free), size=n)]
    if max_len is None:
        b = free[rng.integers(len(free), size=n)]
    else:
        # free cells near a: rejection-sample offsets
        b = np.empty_like(a)
        todo = np.arange(n)
        while len(todo):
            off = rng.integers(-int(max_len), int(max_len) + 1, size=(len(todo), 2))
            cand = a[todo] + off
            ok = (
                (cand[:, 0] >= 0) & (cand[:, 0] < grid.cols)
                & (cand[:, 1] >= 0) & (cand[:, 1] < grid.rows)
                & (np.hypot(off[:, 0], off[:, 1]) <= max_len) & np.any(off != 0, axis=1)
            )
            ok[ok] = ~grid.occupied[cand[ok, 1], cand[ok, 0]]
            b[todo[ok]] = cand[ok]
            todo = todo[~ok]
    return grid.cell_to_world(a), grid.cell_to_world(b)


def naive_checker(world: FclWorld, radius: float):
    """The textbook query for comparison: a new Capsule, CollisionObject and Transform per call."""
    import math

    import fcl

    target = world._world
    s, (ox, oy), z = world._scale, world._offset, world._zmid

    def free(p, q):
        x0, y0, x1, y1 = (p[0] - ox) / s, (p[1] - oy) / s, (q[0] - ox) / s, (q[1] - oy) / s
        if world._inside(x0, y0):
            return False
        d = np.array([x1 - x0, y1 - y0, 0.0])
        length = float(np.linalg.norm(d))
        axis = np.cross([0.0, 0.0, 1.0], d / length)
        quat = np.array([math.sqrt(0.5), *(axis * math.sqrt(0.5))])
        obj = fcl.CollisionObject(
            fcl.Capsule(max(radius / s, 1e-9), length),
            fcl.Transform(quat, np.array([(x0 + x1) / 2, (y0 + y1) / 2, z])),
        )
        return fcl.collide(obj, target, fcl.CollisionRequest(), fcl.CollisionResult()) == 0

    return free


def best_us(make, n: int, repeat: int, chunks: int = 10) -> float:
    """
    µs per item of ``make(lo, hi)()`` over items [0, n): each of ``chunks`` slices is
    timed ``repeat`` times and its best time kept, so load spikes of a shared machine
    drop out; the sum of the bests is divided by n.
    """
    bounds = np.linspace(0, n, chunks + 1).astype(int)
    total = 0.0
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        fn = make(lo, hi)
        best = float("inf")
        for _ in range(repeat):
            t = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t)
        total += best
    return total / n * 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--maps", nargs="+", default=list(MAPS),
                    help="Moving AI maps (names in ../shared/data/movingai, or paths)")
    ap.add_argument("--segments", type=int, default=5000, help="segments per set (default 5000)")
    ap.add_argument("--repeat", type=int, default=5, help="timing repeats, best taken (default 5)")
    ap.add_argument("--radius", type=float, default=0.5,
                    help="disc radius in cells for the r > 0 column (default 0.5)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    worlds = []
    print("| map | size | obstacle cells | rectangles | box triangles | box build (s) "
          "| wall triangles (default) | wall build (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.maps:
        path = Path(name) if Path(name).exists() else DATA / name
        grid = OccupancyGrid.from_movingai(path)
        boxes = FclWorld.from_grid(grid, walls=False, cache=False)
        world = FclWorld.from_grid(grid, cache=False)
        worlds.append((path.name, grid, world))
        print(
            f"| {path.name} | {grid.cols}x{grid.rows} | {int(grid.occupied.sum())} "
            f"| {len(boxes.rectangles)} | {boxes.triangles} | {boxes.build_time_s:.3f} "
            f"| {world.triangles} | {world.build_time_s:.3f} |"
        )
    print()
    print(f"µs per segment check (per 1/10 slice best of {args.repeat}), "
          f"{args.segments} segments per row "
          "(short: <= 16 cells, the pruning regime; long: any two free cells)")
    print()
    print(f"| map | segments | free % | grid call | grid many | FCL r=0 | FCL r={args.radius:g} "
          f"| naive FCL r={args.radius:g} | FCL many r=0 | FCL many r={args.radius:g} "
          "| FCL r=0 / grid call | agree r=0 % |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, grid, world in worlds:
        for label, max_len in (("tiny", 1.0), ("short", 16.0), ("long", None)):
            P, Q = segments(grid, args.segments, max_len, rng)
            Pl, Ql = P.tolist(), Q.tolist()
            gc = GridSegmentChecker(grid)
            f0 = FclSegmentChecker(world, 0.0)
            fr = FclSegmentChecker(world, args.radius * grid.resolution)
            n = len(P)
            nv = naive_checker(world, args.radius * grid.resolution)

            def calls(fn):
                return lambda lo, hi: lambda: [fn(p, q) for p, q in zip(Pl[lo:hi], Ql[lo:hi])]

            t_grid = best_us(calls(gc), n, args.repeat)
            t_many = best_us(lambda lo, hi: lambda: gc.many(P[lo:hi], Q[lo:hi]), n, args.repeat)
            t_f0 = best_us(calls(f0), n, args.repeat)
            t_fr = best_us(calls(fr), n, args.repeat)
            t_naive = best_us(calls(nv), n, args.repeat)
            t_b0 = best_us(lambda lo, hi: lambda: f0.many(P[lo:hi], Q[lo:hi]), n, args.repeat)
            t_br = best_us(lambda lo, hi: lambda: fr.many(P[lo:hi], Q[lo:hi]), n, args.repeat)
            want, got = gc.many(P, Q), f0.many(P, Q)
            one = np.array([f0(p, q) for p, q in zip(Pl, Ql)])
            if not np.array_equal(got, one):
                raise SystemExit(f"{name}: FCL many differs from the one-by-one calls")
            print(
                f"| {name} | {label} | {100 * want.mean():.1f} | {t_grid:.2f} | {t_many:.2f} "
                f"| {t_f0:.2f} | {t_fr:.2f} | {t_naive:.2f} | {t_b0:.2f} | {t_br:.2f} "
                f"| {t_f0 / t_grid:.1f}x | {100 * np.mean(want == got):.2f} |"
            )
    print()
    ompl_table(worlds[0][1], worlds[0][2], args, rng)
    return 0


def ompl_table(grid: OccupancyGrid, world: FclWorld, args, rng) -> None:
    """µs per isValid / checkMotion call of the OMPL adapters on the first map."""
    from ompl import base as ob

    from ompl_improved_astar.validity import FclMotionValidator, FclStateValidityChecker

    res = grid.resolution
    bar = (np.array([[-2, -0.5], [2, -0.5], [2, 0.5], [-2, 0.5]]) * res).tolist()
    n = max(200, args.segments // 10)
    P, Q = segments(grid, n, 16.0, rng)
    yaw = rng.uniform(-np.pi, np.pi, size=(n, 2))
    print(f"OMPL adapters on {grid.name}: µs per call (per 1/10 slice best of {args.repeat}), "
          f"{n} calls "
          "(motions: short segments; SE2 yaw changes uniformly random)")
    print()
    print("| space | footprint | isValid | checkMotion | valid motions % |")
    print("|---|---|---|---|---|")
    cases = (("r2", 0.5 * res, "disc r=0.5 cell"), ("se2", 0.5 * res, "disc r=0.5 cell"),
             ("se2", bar, "4x1 cell rectangle"))
    for kind, fp, label in cases:
        space = ob.SE2StateSpace() if kind == "se2" else ob.RealVectorStateSpace(2)
        b = ob.RealVectorBounds(2)
        (x0, y0), (x1, y1) = grid.bounds
        b.setLow(0, x0)
        b.setLow(1, y0)
        b.setHigh(0, x1)
        b.setHigh(1, y1)
        space.setBounds(b)
        si = ob.SpaceInformation(space)
        svc, mv = FclStateValidityChecker(si, world, fp), FclMotionValidator(si, world, fp)
        states = []
        for (px, py), (qx, qy), (ta, tb) in zip(P, Q, yaw):
            s1, s2 = space.allocState(), space.allocState()
            if kind == "se2":
                s1.setX(px), s1.setY(py), s1.setYaw(ta)
                s2.setX(qx), s2.setY(qy), s2.setYaw(tb)
            else:
                s1[0], s1[1], s2[0], s2[1] = px, py, qx, qy
            states.append((s1, s2))
        t_valid = best_us(
            lambda lo, hi: lambda: [svc.isValid(s1) for s1, _ in states[lo:hi]], n, args.repeat
        )
        mv.reset_counts()
        t_motion = best_us(
            lambda lo, hi: lambda: [mv.checkMotion(s1, s2) for s1, s2 in states[lo:hi]],
            n,
            args.repeat,
        )
        frac = 100 * mv.valid_fraction()
        print(f"| {kind} | {label} | {t_valid:.1f} | {t_motion:.1f} | {frac:.1f} |")


if __name__ == "__main__":
    raise SystemExit(main())
