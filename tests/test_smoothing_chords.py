"""
The short-chord fast path of the compiled line of sight (a segment whose grown
bounding box meets only free cells is free without a walk) against the
independent shapely reference, on the short chords the smoothing and pruning
test most: endpoints on and off grid lines and lattice points, through and
along them (the snap band of 1e-9 around the lines is left out: there the
reference and the core's snapping rule differ by design, see test_simplify.TOL).
"""

from __future__ import annotations

import numpy as np
import pytest
from test_simplify import free_by_reference

from ompl_improved_astar import _core


def chords(rng, n, size):
    base = rng.integers(1, size - 1, (n, 2)).astype(float)
    p = base + rng.choice([0.0, 0.5, 0.25, 0.75, 1.0], (n, 2))
    step = rng.choice([0.0, 0.25, 0.5, 1.0, 1.5, -0.25, -0.5, -1.0, -1.5, 1.75], (n, 2))
    random = rng.random(n) < 0.3
    step[random] = rng.uniform(-1.9, 1.9, (int(random.sum()), 2))
    return p, p + step


@pytest.mark.parametrize("seed", range(6))
def test_short_chords_agree_with_shapely(seed):
    rng = np.random.default_rng(seed)
    occ = rng.random((7, 7)) < 0.4
    u8 = occ.astype(np.uint8)
    p, q = chords(rng, 400, 7)
    assert len(p) == 400
    for a, b in zip(p, q):
        got = _core.segment_free(u8, a[0], a[1], b[0], b[1])
        assert got == free_by_reference(occ, a, b), (a.tolist(), b.tolist())
