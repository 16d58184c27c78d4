"""
_quiet.py
---------

:func:`quiet_warnings`: within a block, warnings of the NumPy layer's loggers
become debug messages. The OMPL adapters use it around the stage chain: a
fallback that is part of normal operation (the B-spline keeping the pruned
polyline at a corner, pruning keeping an input segment at an internal
bisection point) is a result field of the planner / simplifier, named in the
user's terms, not a warning on every solve.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator

__all__ = ["quiet_warnings", "STAGE_LOGGERS"]

#: the loggers of the stage chain (pipeline.improve_path and what it calls)
STAGE_LOGGERS = ("ompl_improved_astar.simplify", "ompl_improved_astar.smoothing")


class _Demote(logging.Filter):
    """Re-emit warnings at debug level (dropped unless the logger is enabled for debug)."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.levelno == logging.WARNING:
            record.levelno, record.levelname = logging.DEBUG, "DEBUG"
            return logging.getLogger(record.name).isEnabledFor(logging.DEBUG)
        return True


@contextlib.contextmanager
def quiet_warnings(*names: str) -> Iterator[None]:
    """Within the block, warnings of the named loggers (default: the stage chain's) are debug."""
    f = _Demote()
    loggers = [logging.getLogger(n) for n in (names or STAGE_LOGGERS)]
    for lg in loggers:
        lg.addFilter(f)
    try:
        yield
    finally:
        for lg in loggers:
            lg.removeFilter(f)
