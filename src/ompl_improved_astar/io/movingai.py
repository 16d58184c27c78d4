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
from .images import MAX_MAP_CELLS

__all__ = ["MOVINGAI_PASSABLE", "MOVINGAI_BLOCKED", "load_movingai", "parse_movingai"]

#: Moving AI terrain characters: passable and blocked.
MOVINGAI_PASSABLE = frozenset(".GS")
MOVINGAI_BLOCKED = frozenset("@OTW")


#: byte -> 0 passable, 1 blocked, 2 not a terrain character
_TERRAIN = np.full(256, 2, dtype=np.uint8)
_TERRAIN[[ord(c) for c in MOVINGAI_PASSABLE]] = 0
_TERRAIN[[ord(c) for c in MOVINGAI_BLOCKED]] = 1


def load_movingai(path: str | os.PathLike) -> OccupancyGrid:
    """
    A grid from a Moving AI ``.map`` file.

    World x = column, y = row of the file, resolution 1, origin (0, 0):
    array row r is file row r. Reading costs about the file's size plus one
    byte per cell.
    """
    path = Path(path)
    if not path.is_file():
        raise MapFileNotFoundError(f"map file {str(path)!r} does not exist")
    data = path.read_bytes()
    return OccupancyGrid(parse_movingai(data, str(path)), 1.0, (0.0, 0.0), path.name, copy=False)


def _header_lines(data: bytes, source: str) -> tuple[list[str], int]:
    """The four header lines (decoded) and the offset of the first map row."""
    lines, pos = [], 0
    for _ in range(4):
        end = data.find(b"\n", pos, pos + 4096)
        if end < 0:
            if len(data) - pos > 4096:
                raise MapFormatError(f"{source}: header line {len(lines) + 1} is too long for a Moving AI map")
            if len(lines) < 3:
                raise MapFormatError(f"{source}: too short for a Moving AI map header (4 lines)")
            end = len(data)
        try:
            lines.append(data[pos:end].decode("ascii").rstrip("\r"))
        except UnicodeDecodeError as exc:
            raise MapFormatError(f"{source}: not an ASCII Moving AI map ({exc})") from None
        pos = end + 1
    return lines, min(pos, len(data))


def parse_movingai(data: bytes | list[str], source: str) -> NDArray[np.bool_]:
    """
    Parse a Moving AI map (the file's bytes, or its lines); rows in file order
    (row 0 = first map line). Sizes are checked against the data before any
    grid-sized allocation.
    """
    if isinstance(data, list):
        data = "\n".join(data).encode("ascii", errors="replace")
    lines, offset = _header_lines(data, source)

    def header(i: int, key: str) -> str:
        parts = lines[i].split()
        if len(parts) < 1 or parts[0].lower() != key:
            raise MapFormatError(f"{source}: line {i + 1} should start with {key!r}, got {lines[i][:80]!r}")
        return " ".join(parts[1:])

    kind = header(0, "type")
    if kind != "octile":
        raise MapFormatError(f"{source}: map type {kind[:40]!r} is not supported (expected 'octile')")
    dims = {}
    for i, key in ((1, "height"), (2, "width")):
        val = header(i, key)
        if not val.isascii() or not val.isdigit() or len(val) > 18:
            try:
                v = int(val)
            except ValueError:
                raise MapFormatError(f"{source}: line {i + 1}: {key} {val[:40]!r} is not an integer") from None
            if v < 1:
                raise MapFormatError(f"{source}: line {i + 1}: {key} must be >= 1, got {v}")
            raise MapFormatError(f"{source}: line {i + 1}: {key} {val[:40]} is too large for a map")
        dims[key] = int(val)
        if dims[key] < 1:
            raise MapFormatError(f"{source}: line {i + 1}: {key} must be >= 1, got {dims[key]}")
    if lines[3].strip().lower() != "map":
        raise MapFormatError(f"{source}: line 4 should be 'map', got {lines[3][:80]!r}")
    height, width = dims["height"], dims["width"]
    if height * width > MAX_MAP_CELLS:
        raise MapFormatError(
            f"{source}: {width} x {height} = {width * height} cells is more than a map may have ({MAX_MAP_CELLS})"
        )
    body = memoryview(data)[offset:]
    codes = _regular_rows(body, height, width)
    if codes is None:
        codes = _irregular_rows(bytes(body), height, width, source)
    vals = _TERRAIN[codes]
    if vals.max(initial=0) == 2:
        r, c = (int(v) for v in np.argwhere(vals == 2)[0])
        ch = chr(int(codes[r, c]))
        raise MapFormatError(f"{source}: line {r + 5}, column {c}: unknown terrain character {ch!r}")
    return vals.view(np.bool_)


def _regular_rows(body: memoryview, height: int, width: int) -> NDArray[np.uint8] | None:
    """The map rows as a (height, width) view when every row ends in LF (or CRLF) exactly; else None."""
    raw = np.frombuffer(body, dtype=np.uint8)
    for eol in (1, 2):
        stride = width + eol
        n, need = len(raw), height * stride
        if n >= need:
            if n > need and raw[need:].tobytes().strip():
                continue  # more than trailing blank lines: let the row-by-row parser say what
            full = raw[:need]
        elif n == need - eol and n and raw[-1] not in (10, 13):  # no newline after the last row
            full = np.concatenate([raw, np.frombuffer(b"\r\n"[-eol:], dtype=np.uint8)])
        else:
            continue
        rows = full.reshape(height, stride)
        ends = rows[:, width:]
        if eol == 1 and np.all(ends[:, 0] == 10):
            return rows[:, :width]
        if eol == 2 and np.all(ends[:, 0] == 13) and np.all(ends[:, 1] == 10):
            return rows[:, :width]
    return None


def _irregular_rows(body: bytes, height: int, width: int, source: str) -> NDArray[np.uint8]:
    """Row by row (trailing CR per row tolerated, trailing empty lines dropped), with line-numbered errors."""
    rows = body.split(b"\n")
    rows = [r[:-1] if r.endswith(b"\r") else r for r in rows]
    while rows and rows[-1] == b"":
        rows.pop()
    if len(rows) != height:
        raise MapFormatError(f"{source}: header says height {height} but the map has {len(rows)} rows")
    for r, row in enumerate(rows):
        if len(row) != width:
            raise MapFormatError(
                f"{source}: line {r + 5}: row {r} has {len(row)} characters, header says width {width}"
            )
    return np.frombuffer(b"".join(rows), dtype=np.uint8).reshape(height, width)
