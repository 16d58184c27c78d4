"""
The compiled sampler (bspline.h: the arc-length table in SIMD lanes, the batched samples)
returns bit for bit the documented per-piece rule, written here once more in plain NumPy
element-wise steps (the same IEEE operations in the same order: no BLAS, no fused
multiply-add, a sequential running sum).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ompl_improved_astar.smoothing import BSPLINE_BASIS, bspline_points

T_GAP = 1e-9


def horner(a, b, c, d, t):
    return ((a * t + b) * t + c) * t + d


def piece_samples(E, j, h):
    """Piece j's parameters and points by the module's rule (bspline.h, BSplinePieceSampler)."""
    e = E[j : j + 4]
    # coefficients of t^3, t^2, t, 1: 0 + M_r0 E_j + M_r1 E_j+1 + M_r2 E_j+2 + M_r3 E_j+3, in that order
    a, b, c, d = (((((0.0 + BSPLINE_BASIS[r, 0] * e[0]) + BSPLINE_BASIS[r, 1] * e[1]) + BSPLINE_BASIS[r, 2] * e[2])
                   + BSPLINE_BASIS[r, 3] * e[3]) for r in range(4))
    edge = e[1:] - e[:-1]
    lens = np.sqrt(edge[:, 0] * edge[:, 0] + edge[:, 1] * edge[:, 1])
    window = (lens[0] + lens[1]) + lens[2]
    nd = max(4, math.ceil(window / h))
    inv = 1.0 / np.float64(nd)
    t = np.arange(nd + 1, dtype=np.float64) * inv
    X = horner(a[0], b[0], c[0], d[0], t)
    Y = horner(a[1], b[1], c[1], d[1], t)
    dx, dy = X[1:] - X[:-1], Y[1:] - Y[:-1]
    S = np.concatenate([[0.0], np.add.accumulate(np.sqrt(dx * dx + dy * dy))])
    L = S[nd]
    m = max(1, math.ceil(L / h - 1e-9)) if L > 0.0 else 1
    ts, pts = [0.0], [horner(a, b, c, d, np.float64(0.0))]
    last = np.float64(0.0)
    for k in range(1, m):
        target = L * np.float64(k) / np.float64(m)
        i = int(np.searchsorted(S[1:nd], target, side="left")) + 1  # the first of 1 .. nd - 1 that reaches it, else nd
        f = min(max((target - S[i - 1]) / (S[i] - S[i - 1]), 0.0), 1.0)
        ta, tb = np.float64(i - 1) * inv, np.float64(i) * inv
        tt = ta + f * (tb - ta)
        if not (tt > last + T_GAP) or not (tt < 1.0 - T_GAP):
            continue
        ts.append(tt)
        pts.append(horner(a, b, c, d, tt))
        last = tt
    return np.array(ts), np.array(pts)


def reference_points(E, h):
    us, ps = [], []
    pieces = len(E) - 3
    for j in range(pieces):
        t, p = piece_samples(E, j, h)
        us.append(np.float64(j) + t)
        ps.append(p)
    a, b, c, d = (((((0.0 + BSPLINE_BASIS[r, 0] * E[pieces - 1]) + BSPLINE_BASIS[r, 1] * E[pieces])
                    + BSPLINE_BASIS[r, 2] * E[pieces + 1]) + BSPLINE_BASIS[r, 3] * E[pieces + 2]) for r in range(4))
    us.append(np.array([float(pieces)]))
    ps.append(horner(a, b, c, d, np.float64(1.0))[None, :])
    return np.concatenate(ps), np.concatenate(us)


@pytest.mark.parametrize("seed", range(12))
def test_samples_bit_for_bit_the_rule(seed):
    # pieces from a few dense points (the lanes' tails) to thousands (the four- and two-lane
    # loops), repeated control points (tripled ends and corners), far from the origin too
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 30))
    E = rng.uniform(-1, 1, (n, 2)) * rng.choice([1.0, 20.0, 100.0]) + rng.choice([0.0, 5e3])
    reps = rng.integers(1, 4, n) if seed % 2 else np.ones(n, dtype=np.int64)
    E = np.repeat(E, reps, axis=0)
    if len(E) < 4:
        E = np.repeat(E, 4, axis=0)
    h = float(rng.choice([0.04, 0.1, 0.25, 1.0, 7.0]))
    with np.errstate(all="ignore"):
        want_p, want_u = reference_points(E, h)
    got_p, got_u = bspline_points(E, h)
    assert got_u.tobytes() == want_u.tobytes()
    assert got_p.tobytes() == want_p.tobytes()


@pytest.mark.parametrize("nd_target", [4, 5, 6, 7, 8, 9, 10, 11, 13, 17])
def test_every_lane_tail(nd_target):
    # one piece whose table has exactly nd_target steps: every remainder of the four- and
    # two-lane loops (window / h just below nd_target)
    E = np.array([[0.0, 0.0], [1.0, 0.3], [2.2, 1.9], [2.5, 3.1]])
    edge = np.diff(E, axis=0)
    window = float(np.sum(np.sqrt(edge[:, 0] ** 2 + edge[:, 1] ** 2)))
    h = window / (nd_target - 0.5)
    with np.errstate(all="ignore"):
        want_p, want_u = reference_points(E, h)
    got_p, got_u = bspline_points(E, h)
    assert got_u.tobytes() == want_u.tobytes()
    assert got_p.tobytes() == want_p.tobytes()
