"""
budget.py
---------

:class:`BudgetChecker`: a segment checker that polls OMPL's termination
condition while a stage runs, so that the planners stop *inside* pruning,
smoothing or a shortest-path search, not only between stages. When the
condition fires it raises :class:`Stopped`, which the planner catches: the
stage's partial work is dropped and the best stage already reached is
returned.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...typed import (
    ArrayLike,
    BatchSegmentChecker,
    CountingChecker,
    NDArray,
    PointChecker,
    SegmentChecker,
)

__all__ = ["BudgetChecker", "Stopped", "POLL_CHECKS", "POLL_CHUNK"]

#: single segment checks between two polls of the termination condition
POLL_CHECKS = 32
#: a batch (``many``) is checked in chunks of this many segments, polling between them
POLL_CHUNK = 256


class Stopped(Exception):
    """The termination condition fired inside a stage (caught by the planner)."""


class BudgetChecker:
    """
    ``checker``, polling ``ptc`` every :data:`POLL_CHECKS` single checks and
    before every chunk of :data:`POLL_CHUNK` segments of a batch; raises
    :class:`Stopped` when it fires. The overrun is at most one chunk.

    Parameters
    ----------
    checker : SegmentChecker
    ptc : callable
      ``ptc() -> bool``, True = stop (an ``ob.PlannerTerminationCondition``).
    """

    def __init__(self, checker: SegmentChecker, ptc: Callable[[], bool]):
        self.checker = checker
        self.ptc = ptc
        self._n = 0

    def _poll(self) -> None:
        if self.ptc():
            raise Stopped

    def __call__(self, p: ArrayLike, q: ArrayLike) -> bool:
        self._n += 1
        if self._n % POLL_CHECKS == 0:
            self._poll()
        return bool(self.checker(p, q))

    def many(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, in chunks with a poll before each."""
        P, Q = np.atleast_2d(p), np.atleast_2d(q)
        out = np.empty(len(P), dtype=bool)
        inner = self.checker
        for lo in range(0, len(P), POLL_CHUNK):
            self._poll()
            hi = min(len(P), lo + POLL_CHUNK)
            if isinstance(inner, BatchSegmentChecker):
                out[lo:hi] = np.asarray(inner.many(P[lo:hi], Q[lo:hi]), dtype=bool)
            else:
                out[lo:hi] = [bool(inner(a, b)) for a, b in zip(P[lo:hi], Q[lo:hi], strict=True)]
        return out

    def point_free(self, p: ArrayLike) -> bool:
        inner = self.checker
        return bool(inner.point_free(p)) if isinstance(inner, PointChecker) else True

    @property
    def checks(self) -> int:
        inner = self.checker
        return int(inner.checks) if isinstance(inner, CountingChecker) else 0
