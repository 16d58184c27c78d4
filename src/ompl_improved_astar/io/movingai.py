"""
io/movingai.py
--------------

Moving AI ``.map`` files (``type octile``; ``.GS`` passable, ``@OTW``
blocked; CRLF tolerated), as used by the grid path-finding benchmarks of
https://movingai.com/benchmarks/grids.html.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import MapFileNotFoundError, MapFormatError
from ..grid import OccupancyGrid
from ..typed import NDArray

__all__ = ["MOVINGAI_PASSABLE", "MOVINGAI_BLOCKED", "load_movingai", "parse_movingai"]

#: Moving AI terrain characters: passable and blocked.
MOVINGAI_PASSABLE = frozenset(".GS")
MOVINGAI_BLOCKED = frozenset("@OTW")


def load_movingai(path: str | os.PathLike) -> OccupancyGrid:
    """
    A grid from a Moving AI ``.map`` file.

    World x = column, y = row of the file, resolution 1, origin (0, 0):
    array row r is file row r.
    """
    path = Path(path)
    if not path.is_file():
        raise MapFileNotFoundError(f"map file {str(path)!r} does not exist")
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except UnicodeDecodeError as exc:
        raise MapFormatError(f"{path}: not an ASCII Moving AI map ({exc})") from None
    return OccupancyGrid(parse_movingai(lines, str(path)), 1.0, (0.0, 0.0), path.name)


def parse_movingai(lines: list[str], source: str) -> NDArray[np.bool_]:
    """Parse the lines of a Moving AI map; rows in file order (row 0 = first map line)."""
    lines = [ln.rstrip("\r") for ln in lines]
    if len(lines) < 4:
        raise MapFormatError(f"{source}: too short for a Moving AI map header (4 lines)")

    def header(i: int, key: str) -> str:
        parts = lines[i].split()
        if len(parts) < 1 or parts[0].lower() != key:
            raise MapFormatError(f"{source}: line {i + 1} should start with {key!r}, got {lines[i]!r}")
        return " ".join(parts[1:])

    kind = header(0, "type")
    if kind != "octile":
        raise MapFormatError(f"{source}: map type {kind!r} is not supported (expected 'octile')")
    dims = {}
    for i, key in ((1, "height"), (2, "width")):
        val = header(i, key)
        try:
            dims[key] = int(val)
        except ValueError:
            raise MapFormatError(f"{source}: line {i + 1}: {key} {val!r} is not an integer") from None
        if dims[key] < 1:
            raise MapFormatError(f"{source}: line {i + 1}: {key} must be >= 1, got {dims[key]}")
    if lines[3].strip().lower() != "map":
        raise MapFormatError(f"{source}: line 4 should be 'map', got {lines[3]!r}")
    height, width = dims["height"], dims["width"]
    body = lines[4:]
    while body and body[-1] == "":
        body.pop()
    if len(body) != height:
        raise MapFormatError(f"{source}: header says height {height} but the map has {len(body)} rows")
    allowed = MOVINGAI_PASSABLE | MOVINGAI_BLOCKED
    occ = np.empty((height, width), dtype=np.bool_)
    for r, row in enumerate(body):
        if len(row) != width:
            raise MapFormatError(
                f"{source}: line {r + 5}: row {r} has {len(row)} characters, header says width {width}"
            )
        bad = set(row) - allowed
        if bad:
            ch = sorted(bad)[0]
            raise MapFormatError(
                f"{source}: line {r + 5}, column {row.index(ch)}: unknown terrain character {ch!r}"
            )
        occ[r] = [ch in MOVINGAI_BLOCKED for ch in row]
    return occ
