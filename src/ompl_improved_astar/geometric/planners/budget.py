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

import threading
import time
from collections.abc import Callable
from typing import TypeVar

import numpy as np

from ...checkers import GridSegmentChecker
from ...typed import (
    ArrayLike,
    BatchSegmentChecker,
    NDArray,
    PointChecker,
    PointLike,
    SegmentChecker,
    checks_answered,
)

__all__ = ["BudgetChecker", "Stopped", "run_polled", "POLL_CHECKS", "POLL_CHUNK", "POLL_SECONDS",
           "POLL_CHUNK_SLOW", "POLL_CHUNK_SLOW_MAX", "YIELD_EVERY", "INLINE_POINTS"]

#: single segment checks between two polls of the termination condition (a poll of OMPL's
#: condition costs far less than a segment check through si)
POLL_CHECKS = 1
#: a batch (``many``) is checked in chunks of this many segments, polling between them
#: (the compiled grid checker's batches; other checkers: POLL_CHUNK_SLOW)
POLL_CHUNK = 256
#: the first chunk of a batch for checkers that are not the compiled grid line of sight; it
#: doubles (up to POLL_CHUNK_SLOW_MAX) while a chunk takes less than POLL_SECONDS / 2 and
#: halves when one takes more than POLL_SECONDS: polls every ~POLL_SECONDS, few overheads
POLL_CHUNK_SLOW = 8
POLL_CHUNK_SLOW_MAX = 256
#: run_polled: seconds between two polls of the termination condition
POLL_SECONDS = 0.002
#: run_polled: the waiting thread's idle work yields the GIL every this many pause() polls
#: (the worker needs it between its compiled calls; Python's switch interval is 5 ms)
YIELD_EVERY = 16
#: run_polled: the waiting thread starts its idle work only after the worker has run this
#: long (seconds): a stage that ends sooner (the usual case) costs no idle work (wasted
#: when the stage's result is valid), and a stop finds the idle work at most this far behind
IDLE_AFTER_SECONDS = POLL_SECONDS
#: a compiled stage on a path of at most this many points runs in the calling thread: its
#: worst case (a few ms on a 256-point path) is below the cost of a worker thread's hand-offs
INLINE_POINTS = 256


T = TypeVar("T")


class Stopped(Exception):
    """The termination condition fired inside a stage (caught by the planner)."""


class BudgetChecker:
    """
    ``checker``, polling ``ptc`` every :data:`POLL_CHECKS` single checks and
    before every chunk of :data:`POLL_CHUNK` (compiled grid checker) segments
    of a batch, or (others) of a chunk sized to take about
    :data:`POLL_SECONDS`; raises :class:`Stopped` when it fires. The overrun
    is at most one chunk. Per solve (not shared between threads).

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
        self._chunk = POLL_CHUNK_SLOW

    def _poll(self) -> None:
        if self.ptc():
            raise Stopped

    def __call__(self, p: PointLike, q: PointLike) -> bool:
        self._n += 1
        if self._n % POLL_CHECKS == 0:
            self._poll()
        return bool(self.checker(p, q))

    def many(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, in chunks with a poll before each."""
        P, Q = np.atleast_2d(p), np.atleast_2d(q)
        out = np.empty(len(P), dtype=bool)
        inner = self.checker
        fast = isinstance(inner, GridSegmentChecker)
        lo = 0
        while lo < len(P):
            self._poll()
            chunk = POLL_CHUNK if fast else self._chunk
            hi = min(len(P), lo + chunk)
            t0 = time.perf_counter()
            if isinstance(inner, BatchSegmentChecker):
                out[lo:hi] = np.asarray(inner.many(P[lo:hi], Q[lo:hi]), dtype=bool)
            else:
                out[lo:hi] = [bool(inner(a, b)) for a, b in zip(P[lo:hi], Q[lo:hi], strict=True)]
            if not fast and hi - lo == chunk:
                dt = time.perf_counter() - t0
                if dt < 0.5 * POLL_SECONDS:
                    self._chunk = min(2 * chunk, POLL_CHUNK_SLOW_MAX)
                elif dt > POLL_SECONDS:
                    self._chunk = max(chunk // 2, 1)
            lo = hi
        return out

    def point_free(self, p: PointLike) -> bool:
        inner = self.checker
        return bool(inner.point_free(p)) if isinstance(inner, PointChecker) else True

    @property
    def checks(self) -> int:
        return checks_answered(self.checker)


def run_polled(
    fn: Callable[[], T],
    ptc: Callable[[], bool],
    idle: Callable[[Callable[[], bool]], bool] | None = None,
) -> T:
    """
    ``fn()`` in a worker thread while this thread polls ``ptc`` every
    :data:`POLL_SECONDS`; raises :class:`Stopped` as soon as ``ptc`` fires.

    For a compiled stage that releases the GIL and cannot poll by itself (the
    exact grid checker's pruning round): the solve returns within the budget.
    An abandoned ``fn`` runs to its end in its (daemon) thread and its result
    is dropped (unless it was given a time limit of its own); ``fn`` must not
    touch shared state.

    ``idle(pause) -> more``: work for this thread while it waits (the planner
    validates a fallback stage); it must poll ``pause()`` between small units
    of work and return when it says so, True iff it has more to do. It runs
    between the polls, so it adds at most one unit to the reaction time. It
    starts once ``fn`` has run :data:`IDLE_AFTER_SECONDS` (a short stage wastes
    none of it).
    """
    box: dict[str, object] = {}

    def work() -> None:
        try:
            box["value"] = fn()
        except BaseException as exc:  # re-raised in the caller's thread
            box["error"] = exc

    t = threading.Thread(target=work, name="ompl_improved_astar-stage", daemon=True)
    t.start()
    more = idle is not None

    polls = 0

    def pause() -> bool:
        nonlocal polls
        polls += 1
        if YIELD_EVERY and polls % YIELD_EVERY == 0:
            time.sleep(0)  # let the worker take the GIL between its compiled calls
        return not t.is_alive() or bool(ptc())

    if more:  # a short stage ends before any idle work (polls as the loop below)
        until = time.perf_counter() + IDLE_AFTER_SECONDS
        while t.is_alive():
            left = until - time.perf_counter()
            if left <= 0.0:
                break
            t.join(min(POLL_SECONDS, left))
            if t.is_alive() and ptc():
                raise Stopped
    while t.is_alive():
        if more:
            assert idle is not None
            more = idle(pause)
        else:
            t.join(POLL_SECONDS)
        if not t.is_alive():
            break
        if ptc():
            raise Stopped
    if "error" in box:
        raise box["error"]  # type: ignore[misc]
    return box["value"]  # type: ignore[return-value]
