"""
io/scenarios.py
---------------

Moving AI scenario files (``.scen``, "version 1" or "1.0"): one path-finding problem
per line, with the optimal 8-connected, no-corner-cutting length.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import MapFormatError
from .files import check_input_file

__all__ = ["Scenario", "read_scenarios", "scenario_map_path"]


@dataclass(frozen=True)
class Scenario:
    """
    One Moving AI problem.

    ``start`` and ``goal`` are (col, row) cells, i.e. (x, y) in the file.
    """

    index: int  # 0-based position in the file (problem order)
    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def read_scenarios(path: str | os.PathLike) -> list[Scenario]:
    """
    Parse a ``.scen`` file completely (all lines are checked before returning).

    Raises
    ------
    MapFileNotFoundError, MapFormatError
    """
    path = check_input_file(path, "scenario file")
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()  # tolerate a BOM
    except UnicodeDecodeError as exc:
        raise MapFormatError(f"{path}: not a text scenario file ({exc})") from None
    lines = [ln.rstrip("\r") for ln in lines]
    if not lines or lines[0].split() not in (["version", "1"], ["version", "1.0"]):  # both are in use
        first = lines[0] if lines else ""
        raise MapFormatError(f"{path}: line 1 should be 'version 1', got {first!r}")
    out: list[Scenario] = []
    for lineno, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split("\t")
        if len(fields) != 9:
            fields = line.split()
        if len(fields) != 9:
            raise MapFormatError(f"{path}: line {lineno}: expected 9 fields, got {len(fields)}")
        try:
            bucket, width, height, sx, sy, gx, gy = (int(fields[i]) for i in (0, 2, 3, 4, 5, 6, 7))
            optimal = float(fields[8])
        except ValueError as exc:
            raise MapFormatError(f"{path}: line {lineno}: {exc}") from None
        if not math.isfinite(optimal) or optimal < 0:
            raise MapFormatError(f"{path}: line {lineno}: optimal length {fields[8]!r} is not a length")
        for name, (x, y) in (("start", (sx, sy)), ("goal", (gx, gy))):
            if not (0 <= x < width and 0 <= y < height):
                raise MapFormatError(
                    f"{path}: line {lineno}: {name} ({x}, {y}) outside the {width}x{height} map"
                )
        out.append(Scenario(len(out), bucket, fields[1], width, height, (sx, sy), (gx, gy), optimal))
    return out


def scenario_map_path(scen_path: str | os.PathLike, scenario: Scenario) -> Path:
    """The map a scenario names, looked up beside the ``.scen`` file (by base name)."""
    scen_path = Path(scen_path)
    return scen_path.parent / Path(scenario.map_name.replace("\\", "/")).name
