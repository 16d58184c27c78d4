"""
records.py
----------

The plain, picklable data of a campaign -- :class:`Problem` (one query on
one map), :class:`WorkUnit` (one run of one planner on one problem),
:class:`RunRecord` (what a unit returns), :class:`CampaignResult` -- and the
vocabulary of the run properties we add to OMPL's (``"name TYPE"``; the
database column is the name with spaces replaced by ``_``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "Problem",
    "WorkUnit",
    "RunRecord",
    "CampaignResult",
    "PATH_PREFIXES",
    "METRIC_COLUMNS",
    "EXTRA_PROPERTIES",
    "OMPL_SIMPLIFIED",
]

#: column prefixes of the three paths measured per run
PATH_PREFIXES = ("solution", "simplified solution", "ias simplified solution")

#: metrics.path_metrics key -> (run property name suffix, OMPL type)
METRIC_COLUMNS = {
    "inflection_points": ("inflection points", "INTEGER"),
    "turning_angle": ("turning angle", "REAL"),
    "smoothness": ("bending energy", "REAL"),
    "max_curvature": ("max curvature", "REAL"),
    "min_clearance": ("min clearance", "REAL"),
}


def _extra_properties() -> tuple[str, ...]:
    out = []
    for prefix in PATH_PREFIXES:
        for suffix, typ in METRIC_COLUMNS.values():
            out.append(f"{prefix} {suffix} {typ}")
        out.append(f"{prefix} turns INTEGER")
        out.append(f"{prefix} exact valid BOOLEAN")
    out += [
        "ias simplified solution length REAL",
        "ias simplified solution segments INTEGER",
        "ias simplification time REAL",
        "astar expansions INTEGER",
        "collision checks INTEGER",
        "state checks INTEGER",
        "motion checks INTEGER",
        "seed INTEGER",
    ]
    return tuple(out)


#: every run property the benchmark adds to OMPL's own ("name TYPE")
EXTRA_PROPERTIES = _extra_properties()

#: the OMPL "simplified solution" properties we compute (as Benchmark.cpp does)
OMPL_SIMPLIFIED = (
    "simplification time REAL",
    "simplified solution length REAL",
    "simplified solution smoothness REAL",
    "simplified solution clearance REAL",
    "simplified solution segments INTEGER",
    "simplified correct solution BOOLEAN",
    "simplified correct solution strict BOOLEAN",
)


@dataclass(frozen=True)
class Problem:
    """
    One start/goal query on one map: one OMPL experiment.

    Attributes
    ----------
    name : str
      Experiment name (no spaces; OMPL's log reader keeps only the last word).
    map_path : str
      Absolute path of the map file (``.map``, ``.yaml``, image).
    start, goal : (float, float), metres
    scenario : str or None
      The ``.scen`` file the query comes from, if any.
    index : int or None
      0-based problem index in ``scenario``.
    optimal_length : float or None
      The scenario's optimal 8-connected grid length (metres), if known.
    """

    name: str
    map_path: str
    start: tuple[float, float]
    goal: tuple[float, float]
    scenario: str | None = None
    index: int | None = None
    optimal_length: float | None = None


@dataclass(frozen=True)
class WorkUnit:
    """
    One run of one planner on one problem: self-contained and picklable.

    Attributes
    ----------
    problem : Problem
    planner : str
      "ImprovedAStar", "AStar" or an ``ompl.geometric`` planner class name.
    run : int
      0-based run index (for bookkeeping; runs are independent).
    time_limit : float, seconds
    memory_limit : float, MB
    motion_validator : {"exact", "discrete"}
      For sampling planners: "exact" checks motions with the exact segment
      checker, "discrete" uses OMPL's DiscreteMotionValidator at the space's
      default resolution.
    simplify : bool
      Also run OMPL's and our path simplifiers on the solution.
    radius : float, metres
      Robot radius (a disc robot).
    collision : {"grid", "fcl"}
      The world's collision backend: "grid" checks states and motions on the
      grid inflated by ``radius`` (exact line of sight); "fcl" checks the
      swept disc of ``radius`` against the raw obstacles with FCL. Our grid
      planners search the inflated grid in both cases (with "fcl" their
      improvement stages also ask FCL).
    """

    problem: Problem
    planner: str
    run: int
    time_limit: float
    memory_limit: float = 4096.0
    motion_validator: str = "exact"
    simplify: bool = True
    radius: float = 0.0
    collision: str = "grid"


@dataclass
class RunRecord:
    """
    The result of one :class:`WorkUnit`, as plain data.

    ``properties`` are OMPL's run properties plus ours (keys ``"name TYPE"``,
    string values, as in the log); ``common`` the planner's parameters;
    ``paths`` maps "solution", "simplified solution", "ias simplified
    solution" to ``(n, 2)`` float arrays (metres).
    """

    unit: WorkUnit
    planner_name: str
    common: dict
    properties: dict
    progress_names: list
    progress: list
    paths: dict
    experiment: dict


@dataclass
class CampaignResult:
    """What :func:`~ompl_improved_astar.tools.benchmark.run_campaign` wrote and measured."""

    out: Path
    database: Path
    logs: list
    figures: list
    records: list
    summary: list
    summary_path: Path
    #: runs in the journal / units of the campaign / units recorded as CRASH (worker deaths)
    done: int = 0
    total: int = 0
    crashed: int = 0
