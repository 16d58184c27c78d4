"""
benchmark.py
------------

Planner benchmarks with OMPL's own tools: every planner (ours and any OMPL
geometric planner) is run by ``ompl.tools.Benchmark`` against the same world,
the OMPL log files are written by ``Benchmark.saveResultsToFile`` and turned
into the SQLite database of ``ompl_benchmark_statistics`` (Planner Arena
loads it), with our path metrics as extra run properties.

A campaign is a list of :class:`WorkUnit` (one map problem x one planner x
one run), each a plain picklable description that :func:`run_unit` executes
in any process (here: in-process or a ``ProcessPoolExecutor``; later: any
distributed engine). :func:`run_unit` runs a one-run ``ompl.tools.Benchmark``
and returns a :class:`RunRecord` of plain data (OMPL's run properties and
ours, the planner's common parameters, progress data, the paths). The
records of one problem are merged into one OMPL experiment: a fresh
``Benchmark`` whose recorded experiment data (a reference in OMPL 2.0.1,
checked at run time) receives the planners and runs, then
``saveResultsToFile`` writes the log and ``readBenchmarkLog`` /
``computeViews`` (the code behind the ``ompl_benchmark_statistics`` script)
build ``benchmark.db``.

Why not the post-run callback: in OMPL 2.0.1 the properties a Python post-run
event writes are lost (the event gets a copy), and when the callback runs the
solution has already been simplified in place. So the one-run Benchmark runs
with ``Request.simplify = False``; the post-run event records the raw
solution, runs OMPL's simplifier on a copy exactly as ``Benchmark.cpp`` does
(``simplifyMax`` of the setup's path simplifier, same column names:
``simplified solution length REAL`` etc.) and our
:class:`~ompl_improved_astar.path_simplifier.PathSimplifier`, and appends
everything to a Python list that is merged into the run afterwards.

Extra run properties (``name TYPE``; the database column is the name with
spaces replaced by ``_``), for ``P`` in ``solution`` (the planner's path),
``simplified solution`` (after OMPL's simplifier) and ``ias simplified
solution`` (after our PathSimplifier):

* ``P inflection points INTEGER`` (turning vertices of a polyline; for a
  B-spline output -- ImprovedAStar's smoothed stage -- the number of turns,
  :func:`metrics.inflection_points` with ``curve=True``), ``P turns INTEGER``
  (the curve count for every path: runs of same-direction turning, does not
  grow with sampling density), ``P turning angle REAL`` (rad),
  ``P bending energy REAL`` (1/m, our sampling-independent smoothness, see
  :mod:`ompl_improved_astar.metrics`), ``P max curvature REAL`` (1/m),
  ``P min clearance REAL`` (m, exact distance of the centre line to the raw
  obstacles, outside the map included, minus the robot radius),
  ``P exact valid BOOLEAN`` (every segment free by the exact check of the
  world's collision backend);
* ``ias simplified solution length REAL``, ``... segments INTEGER``,
  ``ias simplification time REAL`` (s);
* ``astar expansions INTEGER`` (our planners), ``state checks INTEGER``
  (state validity calls during the run), ``motion checks INTEGER`` (calls of
  the exact motion validator; only with ``motion_validator="exact"``, as
  OMPL's DiscreteMotionValidator is C++), ``collision checks INTEGER`` (their
  sum plus the segment checks our planners' improvement stages do
  internally).
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import math
import os
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError, MapFileNotFoundError, QueryError
from .grid import OccupancyGrid, load_map
from .metrics import inflection_points, path_metrics
from .scenarios import read_scenarios, scenario_map_path
from .search import GridSegmentChecker, astar

log = logging.getLogger(__name__)

__all__ = [
    "BenchmarkError",
    "Problem",
    "WorkUnit",
    "RunRecord",
    "CampaignResult",
    "OUR_PLANNERS",
    "available_planners",
    "check_planners",
    "parse_map_spec",
    "make_units",
    "run_unit",
    "write_log",
    "write_database",
    "summarize",
    "summary_markdown",
    "run_campaign",
    "default_query",
    "save_paths",
    "EXTRA_PROPERTIES",
    "PATH_PREFIXES",
    "MOTION_VALIDATORS",
    "COLLISION_BACKENDS",
]

#: our planners (planners.py); every other name is looked up in ompl.geometric
OUR_PLANNERS = ("ImprovedAStar", "AStar")

#: column prefixes of the three paths measured per run
PATH_PREFIXES = ("solution", "simplified solution", "ias simplified solution")

#: metrics.path_metrics key -> (run property name suffix, OMPL type)
_METRIC_COLUMNS = {
    "inflection_points": ("inflection points", "INTEGER"),
    "turning_angle": ("turning angle", "REAL"),
    "smoothness": ("bending energy", "REAL"),
    "max_curvature": ("max curvature", "REAL"),
    "min_clearance": ("min clearance", "REAL"),
}


def _extra_properties() -> tuple[str, ...]:
    out = []
    for prefix in PATH_PREFIXES:
        for suffix, typ in _METRIC_COLUMNS.values():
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
    ]
    return tuple(out)


#: every run property this module adds to OMPL's own ("name TYPE")
EXTRA_PROPERTIES = _extra_properties()

#: the OMPL "simplified solution" properties we compute (as Benchmark.cpp does)
_OMPL_SIMPLIFIED = (
    "simplification time REAL",
    "simplified solution length REAL",
    "simplified solution smoothness REAL",
    "simplified solution clearance REAL",
    "simplified solution segments INTEGER",
    "simplified correct solution BOOLEAN",
    "simplified correct solution strict BOOLEAN",
)

MOTION_VALIDATORS = ("exact", "discrete")
COLLISION_BACKENDS = ("grid", "fcl")


class BenchmarkError(InputError):
    """Bad benchmark input (planner names, budgets, output folder, map specs)."""


# ---------------------------------------------------------------------------------------
# plain, picklable descriptions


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
    """What :func:`run_campaign` wrote and measured."""

    out: Path
    database: Path
    logs: list
    figures: list
    records: list
    summary: list
    summary_path: Path


# ---------------------------------------------------------------------------------------
# input checks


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


def _check_budget(runs, time_limit) -> tuple[int, float]:
    try:
        t = float(time_limit)
    except (TypeError, ValueError):
        raise BenchmarkError(
            f"`time` must be a number of seconds > 0, got {time_limit!r}"
        ) from None
    if not math.isfinite(t) or t <= 0.0:
        raise BenchmarkError(f"`time` must be a number of seconds > 0, got {time_limit!r}")
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise BenchmarkError(f"`runs` must be an integer >= 1, got {runs!r}")
    return int(runs), t


def _check_out(out) -> Path:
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


# ---------------------------------------------------------------------------------------
# map specs


def _bundled_dirs() -> list[Path]:
    here = Path(__file__).resolve().parent
    return [here / "maps", here.parents[1] / "maps"]


def _resolve_map_file(name: str) -> Path:
    p = Path(name).expanduser()
    if p.exists():
        return p.resolve()
    base = Path(name).name
    for d in _bundled_dirs():
        for cand in (d / base, d / f"{base}.map", d / f"{base}.yaml"):
            if cand.is_file():
                return cand.resolve()
    raise MapFileNotFoundError(f"map {name!r} does not exist (not a file, nor a bundled map)")


def _bundled_query(path: Path):
    """The query of ``ompl-improved-astar reproduce`` if ``path`` is the bundled paper map."""
    try:
        from .cli.reproduce import BUNDLED_MAP, BUNDLED_QUERY
    except ImportError:  # pragma: no cover - the reproduce command is optional
        return None
    bundled = [d.resolve() for d in _bundled_dirs()]
    if path.name != BUNDLED_MAP or path.parent.resolve() not in bundled:
        return None
    (sx, sy), (gx, gy) = BUNDLED_QUERY
    return (float(sx), float(sy)), (float(gx), float(gy))


def _parse_indices(text: str, spec: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
                if hi < lo:
                    raise ValueError
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(part))
        except ValueError:
            raise BenchmarkError(
                f"map spec {spec!r}: problem selection {text!r} must be indices like 0,10 or 5-9"
            ) from None
    return out


def default_query(
    grid: OccupancyGrid, free=None
) -> tuple[tuple[float, float], tuple[float, float]]:
    """
    The default query of a map without a scenario: from the free cell centre
    nearest the lower-left corner to the reachable free cell centre nearest
    the upper-right corner (8-connected grid A*).

    Parameters
    ----------
    grid : OccupancyGrid
      The grid to search (inflated by the robot radius, if any).
    free : callable ``free(x, y) -> bool``, optional
      An extra check of the candidate centres (e.g. the FCL disc check).

    Raises
    ------
    BenchmarkError
      If no free start or no reachable goal is found.
    """
    cells = np.argwhere(~grid.occupied)[:, ::-1]  # (col, row)
    centres = grid.cell_to_world(cells) if len(cells) else np.zeros((0, 2))
    rows, cols = grid.shape
    d_start = np.hypot(cells[:, 0], cells[:, 1])
    d_goal = np.hypot(cols - 1 - cells[:, 0], rows - 1 - cells[:, 1])

    def ok(k: int) -> bool:
        return free is None or bool(free(float(centres[k, 0]), float(centres[k, 1])))

    start = next((int(k) for k in np.argsort(d_start, kind="stable")[:4096] if ok(int(k))), None)
    if start is None:
        raise BenchmarkError(f"map {grid.name!r}: no free cell for a default start")
    tried = 0
    for k in np.argsort(d_goal, kind="stable"):
        k = int(k)
        if k == start or not ok(k):
            continue
        if astar(grid, cells[start], cells[k], cells=True).found:
            s, g = centres[start], centres[k]
            return (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))
        tried += 1
        if tried >= 64:
            break
    raise BenchmarkError(f"map {grid.name!r}: no default query (the corners are not connected)")


def parse_map_spec(
    spec: str, start=None, goal=None, *, radius: float = 0.0, collision: str = "grid"
) -> list[Problem]:
    """
    The problems a command-line map spec names.

    Forms
    -----
    ``PATH`` (``.map``, ``.yaml``, ``.png``...; or a bundled map name such as
    ``paper40``)
      One problem: ``start``/``goal`` if given; for the bundled paper map
      the query of ``ompl-improved-astar reproduce``; else
      :func:`default_query` (free for a robot of ``radius`` under the
      ``collision`` backend).
    ``PATH.scen:SEL`` or ``PATH.map:SEL`` (with ``PATH.map.scen`` beside it)
      The Moving AI scenario problems ``SEL`` (0-based, ``0,10`` or
      ``5-9``), start/goal at the centres of the scenario's cells.
    ``PATH.scen``
      The scenario's last problem (the longest bucket).

    Raises
    ------
    BenchmarkError, MapFileNotFoundError, MapFormatError, QueryError
    """
    spec = str(spec)
    sel = None
    base = spec
    head, sep, tail = spec.rpartition(":")
    if sep and head and tail and not tail.startswith(("/", "\\")):
        base, sel = head, tail
    if base.endswith(".scen") or sel is not None:
        scen = Path(base) if base.endswith(".scen") else Path(base + ".scen")
        if not scen.exists() and base.endswith(".map"):
            try:
                scen = Path(str(_resolve_map_file(base)) + ".scen")
            except MapFileNotFoundError:
                pass
        if not scen.exists():
            raise MapFileNotFoundError(
                f"map spec {spec!r}: scenario file {str(scen)!r} does not exist"
            )
        problems = read_scenarios(scen)
        if not problems:
            raise BenchmarkError(f"map spec {spec!r}: scenario {str(scen)!r} has no problems")
        indices = [len(problems) - 1] if sel is None else _parse_indices(sel, spec)
        out = []
        for i in indices:
            if not 0 <= i < len(problems):
                raise BenchmarkError(
                    f"map spec {spec!r}: problem {i} out of range (scenario has {len(problems)})"
                )
            sc = problems[i]
            map_path = scenario_map_path(scen, sc)
            if not map_path.exists():
                raise MapFileNotFoundError(
                    f"map spec {spec!r}: map {str(map_path)!r} does not exist"
                )
            grid = _load_grid(str(map_path.resolve()))
            s = grid.cell_to_world(np.array(sc.start))
            g = grid.cell_to_world(np.array(sc.goal))
            grid.check_point(s, f"{spec}: start")
            grid.check_point(g, f"{spec}: goal")
            out.append(
                Problem(
                    name=f"{map_path.stem}#{i}",
                    map_path=str(map_path.resolve()),
                    start=(float(s[0]), float(s[1])),
                    goal=(float(g[0]), float(g[1])),
                    scenario=str(scen.resolve()),
                    index=i,
                    optimal_length=sc.optimal_length * grid.resolution,
                )
            )
        return out
    path = _resolve_map_file(base)
    grid = _load_grid(str(path))
    if (start is None) != (goal is None):
        raise BenchmarkError("give both `start` and `goal`, or neither")
    if start is None:
        w = _world(str(path), float(radius), collision)
        known = _bundled_query(path)
        if known is not None and all(w.point_free(*q) for q in known):
            s, g = known
        else:
            s, g = default_query(w.grid, w.point_free)
    else:
        s = tuple(float(v) for v in grid.check_point(start, f"{spec}: start"))
        g = tuple(float(v) for v in grid.check_point(goal, f"{spec}: goal"))
    return [Problem(name=path.stem.replace(" ", "_"), map_path=str(path), start=s, goal=g)]


def make_units(
    problems: Sequence[Problem],
    planners: Sequence[str],
    runs: int,
    time_limit: float,
    **options,
) -> list[WorkUnit]:
    """
    All work units of a campaign, ordered problem, run, planner: planners
    take turns, so slow drifts of the machine hit them alike and the progress
    bar's time-left estimate sees the campaign's mix from the start.
    """
    return [
        WorkUnit(problem=p, planner=name, run=r, time_limit=time_limit, **options)
        for p in problems
        for r in range(runs)
        for name in planners
    ]


# ---------------------------------------------------------------------------------------
# the world (cached per process)

_GRIDS: dict = {}
_WORLDS: dict = {}


def _load_grid(path: str) -> OccupancyGrid:
    g = _GRIDS.get(path)
    if g is None:
        g = _GRIDS[path] = load_map(path)
    return g


class _World:
    """
    The world every planner of a unit plans against.

    ``raw`` is the map; ``grid`` the map inflated by the robot radius (what the
    grid planners search and, with the "grid" backend, what is checked);
    ``exact`` the exact segment checker of the backend ("grid": line of sight
    on ``grid``; "fcl": the FCL swept disc of ``radius`` over the raw
    obstacles); ``point_free(x, y)`` its state check; ``clearance`` the
    checker whose ``clearance`` gives the centre line's distance to the raw
    obstacles.
    """

    def __init__(self, map_path: str, radius: float, collision: str = "grid"):
        raw = _load_grid(map_path)
        self.raw = raw
        self.grid = raw.inflate(radius) if radius > 0 else raw
        self.radius = radius
        self.collision = collision
        self.fcl = None
        if collision == "fcl":
            from .collision import FclSegmentChecker, FclWorld

            self.fcl = FclWorld.from_grid(raw)
            self.exact = FclSegmentChecker(self.fcl, radius)
            self.clearance = FclSegmentChecker(self.fcl, 0.0)
            pf = self.exact.point_free

            def point_free(x: float, y: float) -> bool:
                return pf((x, y))

        else:
            from . import _core

            self.exact = GridSegmentChecker(self.grid)
            self.clearance = GridSegmentChecker(raw) if radius > 0 else self.exact
            occ = self.grid.occupied_u8
            (x0, y0), res = self.grid.origin, self.grid.resolution

            def point_free(x: float, y: float) -> bool:
                return _core.point_free(occ, (x - x0) / res, (y - y0) / res)

        self.point_free = point_free


def _world(map_path: str, radius: float, collision: str = "grid") -> _World:
    key = (map_path, float(radius), collision)
    w = _WORLDS.get(key)
    if w is None:
        w = _WORLDS[key] = _World(map_path, radius, collision)
    return w


def _exact_valid(points: np.ndarray, checker) -> bool:
    if len(points) == 0:
        return False
    if not checker.point_free(points[0]):
        return False
    if len(points) == 1:
        return True
    return bool(np.all(checker.many(points[:-1], points[1:])))


def _min_clearance(world: _World, points: np.ndarray) -> float:
    """
    Exact distance (metres) from a path's centre line to the nearest raw
    obstacle, outside the map included (as in the validity checks).
    """
    return world.clearance.min_clearance(points, border=True)


def _metric_props(prefix: str, points: np.ndarray, world: _World, curve: bool = False) -> dict:
    """Our metrics of one path as run properties named ``"<prefix> <metric> <TYPE>"``."""
    out = {}
    m = path_metrics(points, None, curve=curve)
    m["min_clearance"] = _min_clearance(world, points) - world.radius
    for key, (suffix, typ) in _METRIC_COLUMNS.items():
        v = m.get(key)
        if v is None:
            continue
        out[f"{prefix} {suffix} {typ}"] = str(int(v)) if typ == "INTEGER" else repr(float(v))
    out[f"{prefix} turns INTEGER"] = str(inflection_points(points, curve=True))
    out[f"{prefix} exact valid BOOLEAN"] = str(int(_exact_valid(points, world.exact)))
    return out


# ---------------------------------------------------------------------------------------
# one unit of work


def _make_planner(name: str, si, world: _World):
    if name in OUR_PLANNERS:
        from . import planners as _planners

        planner = getattr(_planners, name)(si, grid=world.raw, world=world.fcl)
        planner.setRobotRadius(world.radius)
        return planner
    from ompl import geometric as og

    return getattr(og, name)(si)


def _planner_counters(planner) -> dict:
    """A* expansions and internal segment checks our planners report after a run (if any)."""
    m = getattr(planner, "last_run_metrics", None)
    if not isinstance(m, dict):
        return {}
    return {k: int(m[k]) for k in ("expansions", "collision_checks") if m.get(k) is not None}


class _Counts:
    """State / motion check counters of one unit's checkers."""

    def __init__(self, state, motion, reset, keep=()):
        self.state, self.motion, self.reset = state, motion, reset
        self.keep = keep  # the Python checker objects OMPL holds: alive as long as the unit runs


def _install_checkers(ss, si, world: _World, exact_motion: bool) -> _Counts:
    """
    The world's state validity checker (and, with ``exact_motion``, its exact
    motion validator) on the setup; returns their counters. "fcl": the
    collision module's ``FclStateValidityChecker`` / ``FclMotionValidator``
    (disc of the robot radius); "grid": thin adapters over the inflated
    grid's exact point and segment checks.
    """
    from ompl import base as ob

    if world.collision == "fcl":
        from .validity import FclMotionValidator, FclStateValidityChecker

        svc = FclStateValidityChecker(si, world.fcl, world.radius)
        ss.setStateValidityChecker(svc)
        mv = None
        if exact_motion:
            mv = FclMotionValidator(si, world.fcl, world.radius)
            si.setMotionValidator(mv)

        def reset() -> None:
            svc.reset_counts()
            if mv is not None:
                mv.reset_counts()

        return _Counts(
            lambda: svc.valid_count + svc.invalid_count,
            lambda: 0 if mv is None else mv.valid_count + mv.invalid_count,
            reset,
            (svc, mv),
        )
    n = {"state": 0, "motion": 0}
    point_free, checker = world.point_free, world.exact

    def is_valid(state) -> bool:
        n["state"] += 1
        return point_free(state[0], state[1])

    ss.setStateValidityChecker(is_valid)
    if exact_motion:

        class GridMotionValidator(ob.MotionValidator):
            """Exact grid line of sight between two R^2 states."""

            def checkMotion(self, s1, s2) -> bool:  # noqa: N802 - OMPL API
                n["motion"] += 1
                return checker((s1[0], s1[1]), (s2[0], s2[1]))

        mv = GridMotionValidator(si)
        si.setMotionValidator(mv)
    else:
        mv = None

    def reset() -> None:
        n["state"] = n["motion"] = 0

    return _Counts(lambda: n["state"], lambda: n["motion"], reset, (is_valid, mv))


def run_unit(unit: WorkUnit) -> RunRecord:
    """
    Execute one work unit: a one-run ``ompl.tools.Benchmark`` of one planner.

    Returns plain data (picklable), see :class:`RunRecord`.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import tools as ot

    from .ompl_util import array_to_state, path_to_array

    world = _world(unit.problem.map_path, unit.radius, unit.collision)
    grid = world.grid
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    (xmin, ymin), (xmax, ymax) = grid.bounds
    bounds.setLow(0, float(xmin))
    bounds.setLow(1, float(ymin))
    bounds.setHigh(0, float(xmax))
    bounds.setHigh(1, float(ymax))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    counts = _install_checkers(ss, si, world, unit.motion_validator == "exact")
    start = array_to_state(si, unit.problem.start)
    goal = array_to_state(si, unit.problem.goal)
    ss.setStartAndGoalStates(start, goal)
    planner = _make_planner(unit.planner, si, world)
    bench = ot.Benchmark(ss, unit.problem.name)
    bench.addPlanner(planner)
    collected: list[dict] = []
    errors: list[BaseException] = []

    def post_run(p, run) -> None:
        try:
            collected.append(_post_run(ss, si, p, world, unit, counts, og, path_to_array))
        except BaseException as exc:  # re-raised after benchmark(): never into C++
            errors.append(exc)

    def pre_run(p) -> None:  # Benchmark's setup sampled states: count from here
        counts.reset()

    bench.setPreRunEvent(pre_run)
    bench.setPostRunEvent(post_run)
    req = ot.Request(unit.time_limit, unit.memory_limit, 1, 0.05, False, False, False)
    bench.benchmark(req)
    if errors:
        raise errors[0]
    data = bench.getRecordedExperimentData()
    pe = data.planners[0]
    props = dict(pe.runs[0].to_dict())
    extra = collected[0] if collected else {"props": {}, "paths": {}}
    props.update(extra["props"])
    experiment = {
        "name": data.name,
        "host": data.host,
        "cpuInfo": data.cpuInfo,
        "setupInfo": data.setupInfo,
        "seed": int(data.seed),
        "startTime": data.startTime.isoformat(),
        "totalDuration": float(data.totalDuration),
        "maxMem": float(data.maxMem),
        "maxTime": float(data.maxTime),
    }
    progress = [dict(x) for x in pe.runsProgressData[0]] if len(pe.runsProgressData) else []
    common = dict(pe.common.to_dict())
    # OMPL fills `common` from planner.params(), which our Python planners cannot use in
    # 2.0.1: add their own registry, so the database's planner configuration shows them
    if hasattr(planner, "get_params"):
        common.update(planner.get_params())
    return RunRecord(
        unit=unit,
        planner_name=pe.name,
        common=common,
        properties=props,
        progress_names=list(pe.progressPropertyNames),
        progress=progress,
        paths=extra["paths"],
        experiment=experiment,
    )


def _post_run(ss, si, planner, world, unit, counts, og, path_to_array) -> dict:
    """The post-run event's work: metrics of the raw, OMPL-simplified and our simplified paths."""
    props = {}
    ours = _planner_counters(planner)
    if "expansions" in ours:
        props["astar expansions INTEGER"] = str(ours["expansions"])
    n_state, n_motion = counts.state(), counts.motion()
    props["state checks INTEGER"] = str(n_state)
    if unit.motion_validator == "exact":
        props["motion checks INTEGER"] = str(n_motion)
    props["collision checks INTEGER"] = str(n_state + n_motion + ours.get("collision_checks", 0))
    counts.reset()
    paths: dict = {}
    if not ss.haveSolutionPath():
        return {"props": props, "paths": paths}
    raw = ss.getSolutionPath()
    raw_pts = path_to_array(raw, "R2")
    paths["solution"] = raw_pts
    smoothed = (getattr(planner, "last_run_metrics", None) or {}).get("final_stage") == "smoothed"
    props.update(_metric_props("solution", raw_pts, world, curve=smoothed))
    if not unit.simplify:
        return {"props": props, "paths": paths}
    # OMPL's simplification, as Benchmark.cpp does it (on a copy: the raw path stays)
    simp = og.PathGeometric(raw)
    t0 = time.perf_counter()
    ss.getPathSimplifier().simplifyMax(simp)
    props["simplification time REAL"] = repr(time.perf_counter() - t0)
    props["simplified solution length REAL"] = repr(simp.length())
    props["simplified solution smoothness REAL"] = repr(simp.smoothness())
    props["simplified solution clearance REAL"] = repr(simp.clearance())
    props["simplified solution segments INTEGER"] = str(simp.getStateCount() - 1)
    props["simplified correct solution BOOLEAN"] = str(int(simp.check()))
    space = si.getStateSpace()
    factor = space.getValidSegmentCountFactor()
    space.setValidSegmentCountFactor(factor * 4)
    props["simplified correct solution strict BOOLEAN"] = str(int(simp.check()))
    space.setValidSegmentCountFactor(factor)
    simp_pts = path_to_array(simp, "R2")
    paths["simplified solution"] = simp_pts
    props.update(_metric_props("simplified solution", simp_pts, world))
    pts, dt, smoothed = _our_simplified(si, raw, world.exact)
    paths["ias simplified solution"] = pts
    props["ias simplification time REAL"] = repr(dt)
    props["ias simplified solution length REAL"] = repr(
        float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
    )
    props["ias simplified solution segments INTEGER"] = str(len(pts) - 1)
    props.update(_metric_props("ias simplified solution", pts, world, curve=smoothed))
    return {"props": props, "paths": paths}


def _our_simplified(si, raw, checker):
    """
    Our PathSimplifier on a copy of the raw path (``simplify`` = two-way
    pruning, then the B-spline): (points, seconds, smoothed?).
    """
    from ompl import geometric as og

    from .ompl_util import path_to_array
    from .path_simplifier import PathSimplifier

    path = og.PathGeometric(raw)
    t0 = time.perf_counter()
    ps = PathSimplifier(si, checker)
    ps.simplify(path, smooth=False)
    smoothed = bool(ps.smoothBSpline(path))
    return path_to_array(path, "R2"), time.perf_counter() - t0, smoothed


# ---------------------------------------------------------------------------------------
# merging units into OMPL logs and the database


def _experiment_parameters(problem: Problem, unit: WorkUnit) -> list[tuple[str, str, str]]:
    params = [
        ("map", "VARCHAR(512)", Path(problem.map_path).name),
        ("start_x", "REAL", repr(problem.start[0])),
        ("start_y", "REAL", repr(problem.start[1])),
        ("goal_x", "REAL", repr(problem.goal[0])),
        ("goal_y", "REAL", repr(problem.goal[1])),
        ("robot_radius", "REAL", repr(unit.radius)),
        ("motion_validator", "VARCHAR(16)", unit.motion_validator),
        ("collision", "VARCHAR(16)", unit.collision),
    ]
    if problem.index is not None:
        params.append(("scenario_problem", "INTEGER", str(problem.index)))
    if problem.optimal_length is not None:
        params.append(("optimal_length", "REAL", repr(problem.optimal_length)))
    return params


def _merged_setup_info(records: Sequence[RunRecord]) -> str:
    """The first unit's setup text, with the specs section of every planner (one unit each)."""
    marker = "Properties of benchmarked planners:\n"
    head, sep, _ = records[0].experiment["setupInfo"].partition(marker)
    if not sep:
        return records[0].experiment["setupInfo"]
    sections, seen = [], set()
    for r in records:
        if r.planner_name in seen:
            continue
        seen.add(r.planner_name)
        sections.append(r.experiment["setupInfo"].partition(marker)[2])
    return head + marker + "".join(sections)


def write_log(records: Sequence[RunRecord], path) -> Path:
    """
    Write the records of one problem as one OMPL benchmark log (OMPL's writer).

    A fresh ``ompl.tools.Benchmark`` gets the problem's experiment parameters;
    its recorded experiment data (a reference into the Benchmark in OMPL
    2.0.1) receives the merged planners and runs; ``saveResultsToFile`` writes
    the log. Planners keep the order of their first record.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import tools as ot

    if not records:
        raise BenchmarkError("no records to write")
    first = records[0]
    problem = first.unit.problem
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 1.0)
    ss = og.SimpleSetup(space)
    bench = ot.Benchmark(ss, problem.name)
    for name, typ, value in _experiment_parameters(problem, first.unit):
        bench.addExperimentParameter(name, typ, value)
    data = bench.getRecordedExperimentData()
    exp = first.experiment
    data.name = problem.name
    data.host = exp["host"]
    data.cpuInfo = exp["cpuInfo"]
    data.setupInfo = _merged_setup_info(records)
    data.seed = exp["seed"]
    from datetime import datetime

    data.startTime = datetime.fromisoformat(min(r.experiment["startTime"] for r in records))
    data.totalDuration = float(sum(r.experiment["totalDuration"] for r in records))
    data.maxMem = exp["maxMem"]
    data.maxTime = exp["maxTime"]
    by_planner: dict[str, list[RunRecord]] = {}
    for r in records:
        by_planner.setdefault(r.planner_name, []).append(r)
    data.runCount = max(len(v) for v in by_planner.values())
    planners = []
    for name, recs in by_planner.items():
        recs = sorted(recs, key=lambda r: r.unit.run)
        pe = ot.PlannerExperiment()
        pe.name = name
        common = ot.RunProperties()
        for k, v in recs[0].common.items():
            common[k] = v
        pe.common = common
        runs = []
        for r in recs:
            rp = ot.RunProperties()
            for k, v in r.properties.items():
                rp[k] = v
            runs.append(rp)
        pe.runs = runs
        pe.progressPropertyNames = recs[0].progress_names
        if any(r.progress for r in recs):
            pe.runsProgressData = [r.progress for r in recs]
        planners.append(pe)
    data.planners = planners
    # the data is a reference: make sure our properties really are in what OMPL saves
    check = bench.getRecordedExperimentData()
    for pe, recs in zip(check.planners, by_planner.values(), strict=True):
        for rp, r in zip(pe.runs, sorted(recs, key=lambda r: r.unit.run), strict=True):
            missing = [k for k in r.properties if k not in rp]
            if missing:
                raise RuntimeError(f"OMPL dropped run properties {missing[:3]} before saving")
    path = Path(path)
    if not bench.saveResultsToFile(str(path)):
        raise BenchmarkError(f"could not write the OMPL log {str(path)!r}")
    return path


def write_database(logs: Sequence, database) -> Path:
    """
    Build the SQLite database from OMPL logs, as ``ompl_benchmark_statistics
    LOG... -d DATABASE`` does (overwrites an existing file).
    """
    from ompl.tools import computeViews, readBenchmarkLog

    database = Path(database)
    if database.exists():
        database.unlink()
    with contextlib.redirect_stdout(io.StringIO()):  # it prints "Processing ..." lines
        readBenchmarkLog(str(database), [str(p) for p in logs], False)
        computeViews(str(database), False)
    return database


# ---------------------------------------------------------------------------------------
# summary


def _num(props: dict, key: str):
    v = props.get(key)
    if v is None or v == "":
        return None
    try:
        f = float(v)
    except ValueError:
        return None
    return f if math.isfinite(f) else None


def _mean(values):
    vals = [v for v in values if v is not None]
    return float(np.mean(vals)) if vals else None


def summarize(records: Sequence[RunRecord]) -> list[dict]:
    """
    One row per (problem, planner): runs, solved fraction, exact-valid
    fraction, and means (over solved runs) of time, length, inflection points,
    turning angle, min clearance, and length / inflection points after our
    PathSimplifier.
    """
    groups: dict = {}
    for r in records:
        groups.setdefault((r.unit.problem.name, r.unit.planner), []).append(r)
    rows = []
    for (problem, planner), recs in groups.items():
        props = [r.properties for r in recs]
        solved = [p for p in props if p.get("solved BOOLEAN") == "1"]
        rows.append(
            {
                "problem": problem,
                "planner": planner,
                "runs": len(recs),
                "solved": len(solved) / len(recs),
                "exact_valid": (
                    sum(p.get("solution exact valid BOOLEAN") == "1" for p in solved) / len(solved)
                    if solved
                    else None
                ),
                "time": _mean(_num(p, "time REAL") for p in props),
                "length": _mean(_num(p, "solution length REAL") for p in solved),
                "inflection_points": _mean(
                    _num(p, "solution inflection points INTEGER") for p in solved
                ),
                "turning_angle": _mean(_num(p, "solution turning angle REAL") for p in solved),
                "min_clearance": _mean(_num(p, "solution min clearance REAL") for p in solved),
                "ompl_simplified_length": _mean(
                    _num(p, "simplified solution length REAL") for p in solved
                ),
                "ias_length": _mean(_num(p, "ias simplified solution length REAL") for p in solved),
                "ias_inflection_points": _mean(
                    _num(p, "ias simplified solution inflection points INTEGER") for p in solved
                ),
                "optimal_length": recs[0].unit.problem.optimal_length,
            }
        )
    return rows


def summary_markdown(rows: Sequence[dict]) -> str:
    """The summary rows as a Markdown table (means over solved runs)."""

    def f(v, fmt="{:.2f}"):
        return "–" if v is None else fmt.format(v)

    head = (
        "| problem | planner | solved | exact valid | time (s) | length (m) | inflections | "
        "turning (rad) | min clearance (m) | OMPL-simplified length | ours-simplified length | "
        "ours-simplified inflections |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for r in rows:
        valid = None if r["exact_valid"] is None else 100 * r["exact_valid"]
        cells = [
            r["problem"],
            r["planner"],
            f"{r['solved'] * 100:.0f}%",
            f(valid, "{:.0f}%"),
            f(r["time"], "{:.3f}"),
            f(r["length"]),
            f(r["inflection_points"], "{:.1f}"),
            f(r["turning_angle"]),
            f(r["min_clearance"]),
            f(r["ompl_simplified_length"]),
            f(r["ias_length"]),
            f(r["ias_inflection_points"], "{:.1f}"),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return head + "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------
# the campaign


def _run_all(units: Sequence[WorkUnit], jobs: int, progress) -> list[RunRecord]:
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=len(units), desc="benchmark", unit="run", file=sys.stderr, dynamic_ncols=True
        )
    records: list[RunRecord | None] = [None] * len(units)
    try:
        if jobs <= 1:
            for i, u in enumerate(units):
                if bar is not None:
                    bar.set_postfix_str(f"{u.problem.name} {u.planner}", refresh=False)
                records[i] = run_unit(u)
                if bar is not None:
                    bar.update(1)
        else:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor, as_completed

            ctx = mp.get_context("spawn")
            level = logging.getLogger().getEffectiveLevel()
            with ProcessPoolExecutor(
                max_workers=jobs, mp_context=ctx, initializer=_init_worker, initargs=(level,)
            ) as pool:
                futures = {pool.submit(run_unit, u): i for i, u in enumerate(units)}
                for fut in as_completed(futures):
                    records[futures[fut]] = fut.result()
                    if bar is not None:
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return [r for r in records if r is not None]


def _init_worker(level: int = logging.WARNING) -> None:
    """
    Worker process set-up: the parent's log level, quiet OMPL, and no
    nanobind leak report at exit (results travel back through the pool).
    """
    import atexit

    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    _quiet_ompl()

    def _mute_stderr() -> None:
        try:
            sys.stderr.flush()
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 2)
        except OSError:  # pragma: no cover
            pass

    atexit.register(_mute_stderr)


def _quiet_ompl() -> None:
    """OMPL logs each run at INFO; keep warnings only unless our logging is at DEBUG."""
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_DEBUG if log.isEnabledFor(logging.DEBUG) else ou.LOG_WARN)


def save_paths(records: Sequence[RunRecord], path) -> Path:
    """
    All paths of a campaign as JSON: a list of {problem, map, start, goal,
    planner, run, solved (exact solution), kind, points (metres)}.
    """
    out = []
    for r in records:
        for kind, pts in r.paths.items():
            out.append(
                {
                    "problem": r.unit.problem.name,
                    "map": r.unit.problem.map_path,
                    "start": list(r.unit.problem.start),
                    "goal": list(r.unit.problem.goal),
                    "planner": r.unit.planner,
                    "run": r.unit.run,
                    "solved": r.properties.get("solved BOOLEAN") == "1",
                    "kind": kind,
                    "points": np.asarray(pts).round(6).tolist(),
                }
            )
    path = Path(path)
    path.write_text(json.dumps(out))
    return path


def run_campaign(
    maps: Sequence[str],
    planners: str | Sequence[str] = ("ImprovedAStar", "AStar", "RRTstar", "PRM"),
    runs: int = 10,
    time: float = 1.0,
    out="benchmark",
    *,
    jobs: int = 1,
    motion_validator: str = "exact",
    collision: str = "grid",
    simplify: bool = True,
    radius: float = 0.0,
    start=None,
    goal=None,
    memory_limit: float = 4096.0,
    plots: bool = True,
    progress: bool = True,
) -> CampaignResult:
    """
    Benchmark planners on maps with ``ompl.tools.Benchmark``.

    Parameters
    ----------
    maps : sequence of str
      Map specs (see :func:`parse_map_spec`): files, bundled names,
      ``FILE.scen:0,10``.
    planners : str or sequence of str
      Planner names (comma-separated string allowed); see
      :func:`available_planners`.
    runs : int
      Runs per planner and problem, >= 1.
    time : float, seconds
      Time budget per run, > 0.
    out : path
      Output folder: one OMPL log per problem (``<problem>.log``),
      ``benchmark.db``, ``summary.md``, ``paths.json`` and PNG figures.
    jobs : int
      Parallel worker processes (>= 1); work units are independent.
    motion_validator : {"exact", "discrete"}
      Motion checks for sampling planners (see :class:`WorkUnit`).
    collision : {"grid", "fcl"}
      Collision backend of the world (see :class:`WorkUnit`).
    simplify : bool
      Run OMPL's and our simplifiers on every solution.
    radius : float, metres
      Robot radius (a disc; see ``collision``).
    start, goal : (2,) float, metres, or None
      Query for maps given without a scenario selection.
    memory_limit : float, MB
    plots : bool
      Write the figures (matplotlib).
    progress : bool
      Show a tqdm progress bar on stderr.

    Returns
    -------
    CampaignResult

    Raises
    ------
    BenchmarkError
      Bad planners, budget, jobs, options or output folder (before any run).
    MapFileNotFoundError, MapFormatError, QueryError
      Bad maps or queries (before any run).
    """
    names = check_planners(planners)
    runs, time_limit = _check_budget(runs, time)
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs < 1:
        raise BenchmarkError(f"`jobs` must be an integer >= 1, got {jobs!r}")
    if motion_validator not in MOTION_VALIDATORS:
        raise BenchmarkError(
            f"`motion_validator` must be one of {', '.join(MOTION_VALIDATORS)}, "
            f"got {motion_validator!r}"
        )
    if collision not in COLLISION_BACKENDS:
        raise BenchmarkError(
            f"`collision` must be one of {', '.join(COLLISION_BACKENDS)}, got {collision!r}"
        )
    try:
        radius = float(radius)
    except (TypeError, ValueError):
        raise BenchmarkError(f"`radius` must be a finite number >= 0, got {radius!r}") from None
    if not math.isfinite(radius) or radius < 0:
        raise BenchmarkError(f"`radius` must be a finite number >= 0, got {radius!r}")
    if isinstance(maps, (str, os.PathLike)):
        maps = [maps]
    if not maps:
        raise BenchmarkError("no maps given")
    problems: list[Problem] = []
    for spec in maps:
        problems.extend(parse_map_spec(str(spec), start, goal, radius=radius, collision=collision))
    seen = set()
    for p in problems:
        if p.name in seen:
            raise BenchmarkError(f"problem {p.name!r} is given twice")
        seen.add(p.name)
    for p in problems:
        w = _world(p.map_path, radius, collision)
        for what, q in (("start", p.start), ("goal", p.goal)):
            if radius > 0:
                w.grid.check_point(q, f"{p.name}: {what} (grid inflated by radius {radius:g} m)")
            if not w.point_free(*q):
                raise QueryError(
                    f"{p.name}: {what} ({q[0]:g}, {q[1]:g}) is in collision ({collision} check)"
                )
    out = _check_out(out)
    units = make_units(
        problems,
        names,
        runs,
        time_limit,
        memory_limit=float(memory_limit),
        motion_validator=motion_validator,
        simplify=bool(simplify),
        radius=radius,
        collision=collision,
    )
    log.info("benchmark: %d problems x %d planners x %d runs", len(problems), len(names), runs)
    _quiet_ompl()
    records = _run_all(units, int(jobs), progress)
    logs = []
    for p in problems:
        recs = [r for r in records if r.unit.problem.name == p.name]
        logs.append(write_log(recs, out / f"{_safe(p.name)}.log"))
    database = write_database(logs, out / "benchmark.db")
    rows = summarize(records)
    summary_path = out / "summary.md"
    summary_path.write_text(summary_markdown(rows))
    save_paths(records, out / "paths.json")
    figures = []
    if plots:
        from .plot_benchmark import plot_campaign

        figures = plot_campaign(database, records, out)
    return CampaignResult(out, database, logs, figures, records, rows, summary_path)


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
