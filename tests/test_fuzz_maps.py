"""
Fuzzing the map loaders: a seeded mutator over the real map files (``maps/`` and the
shared Moving AI data) and images derived from them. Every case must give a valid grid
or a clean :class:`ImprovedAStarError`: never another exception, a hang or a huge
allocation (issue 11, item 5).
"""

from __future__ import annotations

import io
import re
import resource
import time
from pathlib import Path

import numpy as np
from conftest import MAPS, MOVINGAI
from PIL import Image

from ompl_improved_astar import ImprovedAStarError, OccupancyGrid, load_map

#: wall-clock budget of the whole fuzz run, seconds (the case count is the goal below it)
BUDGET_S = 30.0
CASES = 3000
MIN_CASES = 800


def _seeds(tmp: Path) -> list[tuple[str, bytes, dict[str, bytes]]]:
    """(suffix, content, sibling files) of every seed file."""
    out = []
    for name in ("paper40.map",):
        out.append((".map", (MAPS / name).read_bytes(), {}))
    for name in ("arena.map", "random-32-32-20.map", "random-64-64-20.map"):
        out.append((".map", (MOVINGAI / name).read_bytes(), {}))
    pgm = (MAPS / "warehouse.pgm").read_bytes()
    out.append((".pgm", pgm, {}))
    grey = np.asarray(Image.open(io.BytesIO(pgm)))
    small = grey[::4, ::4]
    for fmt, suffix, img in (
        ("PNG", ".png", Image.fromarray(small)),
        ("PNG", ".png", Image.fromarray(np.stack([small] * 3, axis=2))),
        ("PNG", ".png", Image.fromarray(small.astype(np.uint16) * 257)),
        ("BMP", ".bmp", Image.fromarray(small)),
        ("PPM", ".ppm", Image.fromarray(np.stack([small] * 3, axis=2))),
        ("PPM", ".pgm", Image.fromarray(small)),
    ):
        buf = io.BytesIO()
        img.save(buf, format=fmt)
        out.append((suffix, buf.getvalue(), {}))
    yaml_text = (MAPS / "warehouse.yaml").read_bytes()
    image_name = re.search(rb"image:\s*(\S+)", yaml_text).group(1).decode()
    out.append((".yaml", yaml_text, {image_name: pgm}))
    return out


_YAML_VALUES = [b"1e-320", b"-1", b"0", b"nan", b".inf", b"[1, 2]", b"{a: 1}", b"'x'", b"1e400", b"",
                b"&a [1, *a]", b"!!python/object:os.system 'true'", b"[[[[[[[[[[1]]]]]]]]]]",
                b"99999999999999999999999999", b"-0.0", b"true"]
_BOMB = b"".join(b"a%d: &a%d [" % (i, i) + b", ".join([b"*a%d" % (i - 1) if i else b"x"] * 9) + b"]\n"
                 for i in range(9))


def _mutate(rng: np.random.Generator, data: bytes, suffix: str) -> bytes:
    b = bytearray(data)
    op = int(rng.integers(0, 8))
    if op == 0 and b:  # flip a few bits
        for _ in range(int(rng.integers(1, 9))):
            i = int(rng.integers(0, len(b)))
            b[i] ^= 1 << int(rng.integers(0, 8))
    elif op == 1 and b:  # overwrite bytes in the header region
        for _ in range(int(rng.integers(1, 6))):
            i = int(rng.integers(0, min(len(b), 96)))
            b[i] = int(rng.integers(0, 256))
    elif op == 2:  # truncate
        b = b[: int(rng.integers(0, len(b) + 1))]
    elif op == 3:  # insert junk
        i = int(rng.integers(0, len(b) + 1))
        b[i:i] = rng.integers(0, 256, int(rng.integers(1, 32))).astype(np.uint8).tobytes()
    elif op == 4:  # replace a number in the header by a random (often huge) one
        head = bytes(b[:128])
        nums = list(re.finditer(rb"\d+", head))
        if nums:
            m = nums[int(rng.integers(0, len(nums)))]
            new = str(int(10 ** rng.uniform(0, 25)) * int(rng.choice([1, -1, 1]))).encode()
            b[m.start():m.end()] = new
    elif op == 5 and suffix == ".yaml":  # a YAML value replaced by something hostile
        lines = bytes(b).split(b"\n")
        keyed = [i for i, ln in enumerate(lines) if b":" in ln]
        if keyed:
            i = keyed[int(rng.integers(0, len(keyed)))]
            key = lines[i].split(b":")[0]
            lines[i] = key + b": " + _YAML_VALUES[int(rng.integers(0, len(_YAML_VALUES)))]
        b = bytearray(b"\n".join(lines))
    elif op == 6 and suffix == ".yaml":  # an alias bomb under a key the loader reads
        key = [b"resolution", b"origin", b"image", b"mode", b"negate"][int(rng.integers(0, 5))]
        b = bytearray(_BOMB + bytes(b).replace(key + b":", b"old_" + key + b":") + b"\n" + key + b": *a8\n")
    else:  # duplicate a chunk
        if len(b) > 2:
            i, j = sorted(int(v) for v in rng.integers(0, len(b), 2))
            b[j:j] = b[i:j][:4096]
    return bytes(b)


def _valid(grid: OccupancyGrid) -> None:
    occ = grid.occupied
    assert occ.dtype == np.bool_ and occ.ndim == 2 and occ.size > 0
    assert grid.resolution > 0 and np.all(np.isfinite(grid.bounds))


def test_fuzzed_maps_load_or_fail_cleanly(tmp_path):
    rng = np.random.default_rng(20261215)
    seeds = _seeds(tmp_path)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB
    t_end = time.perf_counter() + BUDGET_S
    outcomes = {"grid": 0, "error": 0}
    slowest = 0.0
    failures = []
    n = 0
    while n < CASES and time.perf_counter() < t_end:
        suffix, data, siblings = seeds[n % len(seeds)]
        case = _mutate(rng, data, suffix)
        folder = tmp_path / f"c{n % 16}"
        folder.mkdir(exist_ok=True)
        for sib, content in siblings.items():
            (folder / sib).write_bytes(content)
        path = folder / f"map{suffix}"
        path.write_bytes(case)
        t0 = time.perf_counter()
        try:
            _valid(load_map(path))
            outcomes["grid"] += 1
        except ImprovedAStarError:
            outcomes["error"] += 1
        except Exception as exc:  # noqa: BLE001 - what the test looks for
            failures.append((n, suffix, f"{type(exc).__name__}: {exc}"[:200]))
        slowest = max(slowest, time.perf_counter() - t0)
        n += 1
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0) / 1024
    assert not failures, f"{len(failures)} of {n} cases raised a non-library error, e.g. {failures[:5]}"
    assert n >= MIN_CASES, f"only {n} cases in {BUDGET_S} s"
    assert slowest < 5.0, f"slowest case {slowest:.1f} s"
    assert grown_mb < 1024, f"peak RSS grew by {grown_mb:.0f} MB"
    assert outcomes["grid"] > 0 and outcomes["error"] > 0, outcomes
