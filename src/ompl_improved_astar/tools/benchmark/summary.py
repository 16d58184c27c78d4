"""
summary.py
----------

What a campaign reports besides the OMPL logs: the summary table (one row
per problem and planner, printed as Markdown and saved as ``summary.md``)
and every path as ``paths.json``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from .records import RunRecord

__all__ = ["summarize", "summary_markdown", "save_paths"]


def _num(props: dict, key: str) -> float | None:
    v = props.get(key)
    if v is None or v == "":
        return None
    try:
        f = float(v)
    except ValueError:
        return None
    return f if math.isfinite(f) else None


def _mean(values: Iterable[float | None]) -> float | None:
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


def save_paths(records: Sequence[RunRecord], path: str | Path) -> Path:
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
