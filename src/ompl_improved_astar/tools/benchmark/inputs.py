"""
inputs.py
---------

The checks a campaign's inputs pass before any run starts (planner names,
budgets, options, the output folder), and :class:`BenchmarkError`, the error
they raise.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from ... import _checks
from ...errors import InputError

__all__ = [
    "BenchmarkError",
    "OUR_PLANNERS",
    "MOTION_VALIDATORS",
    "COLLISION_BACKENDS",
    "available_planners",
    "check_planners",
    "check_budget",
    "check_choice",
    "check_radius",
    "check_jobs",
    "check_out",
]

#: our planners (geometric.planners); every other name is looked up in ompl.geometric
OUR_PLANNERS = ("ImprovedAStar", "AStar", "AnyAngleShortest")

MOTION_VALIDATORS = ("exact", "discrete")
COLLISION_BACKENDS = ("grid", "fcl")


class BenchmarkError(InputError):
    """Bad benchmark input (planner names, budgets, output folder, map specs)."""


def _as_benchmark_error(check: Callable[..., Any], *args: Any) -> Any:
    """Run a shared input check from ``_checks``, re-raising its InputError as BenchmarkError."""
    try:
        return check(*args)
    except BenchmarkError:
        raise
    except InputError as exc:
        raise BenchmarkError(str(exc)) from None


def available_planners() -> list[str]:
    """Every valid planner name: ours, then the ``ompl.geometric`` planner classes."""
    from ompl import base as ob
    from ompl import geometric as og

    names = []
    for n in dir(og):
        obj = getattr(og, n)
        if isinstance(obj, type) and issubclass(obj, ob.Planner) and obj is not ob.Planner:
            names.append(n)
    return list(OUR_PLANNERS) + sorted(n for n in names if n not in OUR_PLANNERS)


def check_planners(planners: str | Iterable[str]) -> list[str]:
    """
    Split and check planner names.

    Parameters
    ----------
    planners : str or iterable of str
      Names, or one comma-separated string.

    Raises
    ------
    BenchmarkError
      Empty list, a duplicate, or an unknown name (the message lists the
      valid names).
    """
    if isinstance(planners, str):
        planners = planners.split(",")
    names = [p.strip() for p in planners if p.strip()]
    if not names:
        raise BenchmarkError("`planners` is empty; valid names: " + ", ".join(available_planners()))
    valid = available_planners()
    unknown = [n for n in names if n not in valid]
    if unknown:
        raise BenchmarkError(
            f"unknown planner{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))}; "
            f"valid names: {', '.join(valid)}"
        )
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise BenchmarkError(f"planner {dup[0]!r} is listed twice in `planners`")
    return names


def check_budget(runs: Any, time_limit: Any) -> tuple[int, float]:
    """``runs`` as an int >= 1 and ``time_limit`` as seconds > 0 (BenchmarkError otherwise)."""
    t = _as_benchmark_error(_checks.positive, time_limit, "time")
    n = _as_benchmark_error(_checks.integer, runs, "runs", 1)
    return n, t


def check_jobs(jobs: Any) -> int:
    """``jobs`` as an int >= 1."""
    return _as_benchmark_error(_checks.integer, jobs, "jobs", 1)


def check_choice(value: Any, what: str, choices: tuple[str, ...]) -> str:
    """``value`` if it is one of ``choices``."""
    if value not in choices:
        raise BenchmarkError(f"`{what}` must be one of {', '.join(choices)}, got {value!r}")
    return str(value)


def check_radius(radius: Any) -> float:
    """The robot radius as metres >= 0."""
    return _as_benchmark_error(_checks.non_negative, radius, "radius")


def check_out(out: str | Path) -> Path:
    """Create the output folder and prove it is writable."""
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("ok")
        probe.unlink()
    except OSError as exc:
        raise BenchmarkError(
            f"output folder {str(out)!r} is not writable ({exc.strerror or exc})"
        ) from None
    return out
