"""
problems.py
-----------

Map specs (the command line's ``MAP`` arguments) to :class:`Problem` queries,
the work units of a campaign, and the rule that turns problem names into file
names.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import MapFileNotFoundError
from ...grid import OccupancyGrid
from ...scenarios import read_scenarios, scenario_map_path  # TODO(layout): ...io.scenarios
from ...search import astar
from .inputs import BenchmarkError
from .records import Problem, WorkUnit
from .world import load_grid, world

__all__ = ["parse_map_spec", "make_units", "default_query", "file_stem"]

# TODO(io.bundled): BUNDLED_MAP, PAPER_QUERY, the bundled-map lookup and the default query
# live in io/bundled.py once the numpy layer's branch is merged; switch these to it.
_BUNDLED_MAP = "paper40.map"
_PAPER_QUERY = ((1.5, 1.5), (38.5, 38.5))


def _bundled_dirs() -> list[Path]:  # TODO(io.bundled)
    pkg = Path(__file__).resolve().parents[2]
    return [pkg / "maps", pkg.parents[1] / "maps"]


def _resolve_map_file(name: str) -> Path:  # TODO(io.bundled)
    p = Path(name).expanduser()
    if p.exists():
        return p.resolve()
    base = Path(name).name
    for d in _bundled_dirs():
        for cand in (d / base, d / f"{base}.map", d / f"{base}.yaml"):
            if cand.is_file():
                return cand.resolve()
    raise MapFileNotFoundError(f"map {name!r} does not exist (not a file, nor a bundled map)")


def _bundled_query(path: Path):  # TODO(io.bundled)
    """The paper's query if ``path`` is the bundled paper map, else None."""
    bundled = [d.resolve() for d in _bundled_dirs()]
    if path.name != _BUNDLED_MAP or path.parent.resolve() not in bundled:
        return None
    (sx, sy), (gx, gy) = _PAPER_QUERY
    return (float(sx), float(sy)), (float(gx), float(gy))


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
    # TODO(io.bundled): io.bundled.default_query(grid) is the one default-query rule; it
    # needs the `free` hook (FCL disc check) for the benchmark's "fcl" backend.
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
            grid = load_grid(str(map_path.resolve()))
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
    grid = load_grid(str(path))
    if (start is None) != (goal is None):
        raise BenchmarkError("give both `start` and `goal`, or neither")
    if start is None:
        w = world(str(path), float(radius), collision)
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
    **options: Any,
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


def file_stem(name: str) -> str:
    """A problem name as a file-name stem: characters other than ``[A-Za-z0-9._-]`` become ``_``."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
