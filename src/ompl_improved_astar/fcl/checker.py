"""
fcl/checker.py
--------------

:class:`FclSegmentChecker`: the FCL swept disc as a segment checker (it
implements the :mod:`..typed` protocols ``SegmentChecker``,
``BatchSegmentChecker``, ``PointChecker``, ``ClearanceChecker`` and
``CountingChecker``).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..typed import ArrayLike, NDArray, Number, PointLike
from .world import FclWorld, check_radius

__all__ = ["FclSegmentChecker"]


class FclSegmentChecker:
    """
    The FCL swept-disc segment checker (the project's segment-checker protocol).

    ``checker(p, q)`` is True iff a disc of ``radius`` metres moving straight
    from world point p to q stays free in ``world`` (exact swept volume; see
    :class:`FclWorld`).

    Parameters
    ----------
    world : FclWorld
      The obstacles (built once, e.g. ``FclWorld.from_grid(grid)``).
    radius : float, metres
      Robot radius, >= 0 (applied to the raw obstacles: do not inflate the grid too).

    Attributes
    ----------
    checks : int
      Segment checks done (``__call__`` and each row of ``many``).

    Thread-safe apart from the ``checks`` counter (increments may be lost under contention).
    """

    def __init__(self, world: FclWorld, radius: Number = 0.0):
        if not isinstance(world, FclWorld):
            raise InputError(f"`world` must be an FclWorld, got {type(world).__name__}")
        self.world = world
        self.radius = check_radius(radius)
        self.checks = 0

    def __repr__(self) -> str:
        return f"<FclSegmentChecker radius {self.radius:g} m on {self.world!r}>"

    def __call__(self, p: PointLike, q: PointLike) -> bool:
        self.checks += 1
        return self.world.segment_free_xy(
            float(p[0]), float(p[1]), float(q[0]), float(q[1]), self.radius
        )

    def many(self, P: ArrayLike, Q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, True = free."""
        out = self.world.segments_free(P, Q, self.radius)
        self.checks += len(out)
        return out

    def point_free(self, p: PointLike) -> bool:
        """True iff the disc at the world point p is free."""
        return self.world.point_free_xy(float(p[0]), float(p[1]), self.radius)

    def clearance(
        self, points: ArrayLike, max_dist: float = math.inf, border: bool = False
    ) -> NDArray[np.float64]:
        """
        Distance (metres) from each segment of a polyline to the nearest
        obstacle (of the disc's centre line: subtract ``radius`` for the disc's
        own clearance), capped at ``max_dist``; one point gives that point's
        clearance. ``border`` also counts the outside of the bounds as obstacle.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0:
            raise InputError(f"`points` must be an (n, 2) array with n >= 1, got shape {pts.shape}")
        w = self.world
        if len(pts) == 1:
            d = [w.clearance(pts[0], border=border)]
        else:
            d = [w.segment_clearance(a, b, border=border) for a, b in zip(pts[:-1], pts[1:])]
        return np.minimum(np.asarray(d, dtype=np.float64), max_dist)

    def min_clearance(self, points: ArrayLike, max_dist: float = math.inf, border: bool = False) -> float:
        """The smallest of :meth:`clearance` (metres)."""
        return float(np.min(self.clearance(points, max_dist=max_dist, border=border)))
