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
from ...io.bundled import default_query, resolve_map_path
from ...io.scenarios import read_scenarios, scenario_map_path
from .inputs import BenchmarkError
from .records import Problem, WorkUnit
from .world import load_grid, world

__all__ = ["parse_map_spec", "make_units", "default_query", "file_stem"]


def _resolve_map_file(name: str) -> Path:
    """A map file named on the command line (a path or a bundled name), absolute."""
    return resolve_map_path(name).resolve()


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
      One problem: ``start``/``goal`` if given, else
      :func:`~ompl_improved_astar.io.bundled.default_query` (the paper's
      query on the bundled paper map), free for a robot of ``radius`` under
      the ``collision`` backend.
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
        # the one default-query rule (the paper's query on the bundled paper map), free for
        # the robot under the campaign's collision backend
        w = world(str(path), float(radius), collision)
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
