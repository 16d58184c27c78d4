"""
journal.py
----------

The campaign journal: ``journal.jsonl`` in the output folder, one JSON line
per finished run, appended (flushed and fsynced) the moment the run's result
arrives, so an interrupted, killed or crashed campaign keeps every finished
run. Its first line describes the campaign (planners, budget, options, the
problems), which is what ``--resume`` compares and what ``--rebuild`` needs
to write the OMPL logs, ``benchmark.db``, ``summary.md``, ``paths.json`` and
the figures again without running anything.

A line is ``{"key": "<problem>/<planner>/<run>", "record": {...}}`` with the
:class:`RunRecord` as plain JSON (paths as lists of ``[x, y]``). A torn last
line (the process died while writing it) is ignored and cut off on resume.

Also here: the output folder's lock (``.benchmark.lock``, an exclusive
``flock`` held while a campaign writes the folder, released by the kernel if
the process dies).
"""

from __future__ import annotations

import dataclasses
import json
import os
import socket
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from .inputs import BenchmarkError
from .records import Problem, RunRecord, WorkUnit

__all__ = [
    "JOURNAL_NAME",
    "Journal",
    "FolderLock",
    "unit_key",
    "campaign_header",
    "describe_difference",
    "read_journal",
    "record_to_json",
    "record_from_json",
    "unit_to_json",
    "unit_from_json",
]

JOURNAL_NAME = "journal.jsonl"
LOCK_NAME = ".benchmark.lock"
_FORMAT = 1


def unit_key(unit: WorkUnit) -> str:
    """The identity of a unit within its campaign: ``"<problem>/<planner>/<run>"``."""
    return f"{unit.problem.name}/{unit.planner}/{unit.run}"


def campaign_header(
    problems: list[Problem], planners: list[str], runs: int, options: dict[str, Any]
) -> dict:
    """What identifies a campaign (compared by ``--resume``), as plain JSON."""
    return {
        "planners": list(planners),
        "runs": int(runs),
        **{k: options[k] for k in sorted(options)},
        "problems": [dataclasses.asdict(p) for p in problems],
    }


def _problem_label(p: dict) -> str:
    return f"{p['name']} ({Path(p['map_path']).name} {tuple(p['start'])} -> {tuple(p['goal'])})"


def describe_difference(old: dict, new: dict) -> list[str]:
    """The differences between two campaign headers, one phrase each ([] = same campaign)."""
    out = []
    for key in sorted(set(old) | set(new)):
        if key == "problems":
            continue
        a, b = old.get(key), new.get(key)
        if a != b:
            out.append(f"{key}: journal {a!r}, this campaign {b!r}")
    op = {p["name"]: p for p in old.get("problems", [])}
    np_ = {p["name"]: p for p in new.get("problems", [])}
    gone = [n for n in op if n not in np_]
    added = [n for n in np_ if n not in op]
    if gone:
        out.append(
            "problems only in the journal: " + ", ".join(_problem_label(op[n]) for n in gone)
        )
    if added:
        out.append(
            "problems only in this campaign: " + ", ".join(_problem_label(np_[n]) for n in added)
        )
    for n in op:
        if n in np_ and _norm(op[n]) != _norm(np_[n]):
            out.append(
                f"problem {n}: journal {_problem_label(op[n])}, "
                f"this campaign {_problem_label(np_[n])}"
            )
    return out


def _norm(p: dict) -> dict:
    return json.loads(json.dumps(p))  # tuples -> lists, as read back from the journal


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def record_to_json(record: RunRecord) -> dict:
    """A :class:`RunRecord` as plain JSON data (paths rounded to 1e-9 m)."""
    d = dataclasses.asdict(record)
    d["paths"] = {k: np.asarray(v, dtype=float).round(9).tolist() for k, v in record.paths.items()}
    return d


def unit_to_json(unit: WorkUnit) -> dict:
    """A :class:`WorkUnit` as plain JSON data."""
    return _norm(dataclasses.asdict(unit))


def unit_from_json(d: dict) -> WorkUnit:
    """The inverse of :func:`unit_to_json`."""
    u = dict(d)
    p = dict(u.pop("problem"))
    p["start"] = tuple(p["start"])
    p["goal"] = tuple(p["goal"])
    return WorkUnit(problem=Problem(**p), **u)


def record_from_json(d: dict) -> RunRecord:
    """The inverse of :func:`record_to_json`."""
    return RunRecord(
        unit=unit_from_json(d["unit"]),
        planner_name=d["planner_name"],
        common=d["common"],
        properties=d["properties"],
        progress_names=d["progress_names"],
        progress=d["progress"],
        paths={k: np.asarray(v, dtype=float).reshape(-1, 2) for k, v in d["paths"].items()},
        experiment=d["experiment"],
    )


def read_journal(path: str | Path) -> tuple[dict, dict[str, dict], int]:
    """
    The campaign header, the records by unit key (first of each key), and the
    byte length of the well-formed part of the file.

    Raises
    ------
    BenchmarkError
      If the file is not a campaign journal.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise BenchmarkError(f"no campaign journal {str(path)!r}") from None
    header = None
    entries: dict[str, dict] = {}
    good = 0
    pos = 0
    while pos < len(data):
        end = data.find(b"\n", pos)
        if end < 0:
            break  # a torn last line: the writer died in the middle of it
        line = data[pos:end]
        try:
            obj = json.loads(line)
        except ValueError:
            if data.find(b"\n", end + 1) < 0 and end + 1 >= len(data):
                break  # a damaged last line
            raise BenchmarkError(f"{str(path)!r}: line is not JSON: {line[:80]!r}") from None
        if header is None:
            if not isinstance(obj, dict) or obj.get("journal") != _FORMAT:
                raise BenchmarkError(f"{str(path)!r} is not a benchmark campaign journal")
            header = obj["campaign"]
        else:
            entries.setdefault(obj["key"], obj["record"])
        pos = good = end + 1
    if header is None:
        raise BenchmarkError(f"{str(path)!r} is not a benchmark campaign journal")
    return header, entries, good


class Journal:
    """
    An open campaign journal (append mode); every :meth:`append` is on disk
    (``fsync``) when it returns.
    """

    def __init__(self, path: str | Path, header: dict, *, resume: bool):
        self.path = Path(path)
        self.done: dict[str, dict] = {}
        self._f: BinaryIO
        if resume and self.path.exists():
            old, self.done, good = read_journal(self.path)
            diff = describe_difference(old, header)
            if diff:
                raise BenchmarkError(
                    f"--resume: {str(self.path)!r} is the journal of a different campaign ("
                    + "; ".join(diff)
                    + ")"
                )
            self._f = open(self.path, "r+b")  # noqa: SIM115 - closed in close()
            self._f.truncate(good)
            self._f.seek(good)
        else:
            self._f = open(self.path, "wb")  # noqa: SIM115
            self._write({"journal": _FORMAT, "campaign": header})

    def _write(self, obj: dict) -> None:
        self._f.write(json.dumps(obj, default=_plain, allow_nan=True).encode() + b"\n")
        self._f.flush()
        os.fsync(self._f.fileno())

    def append(self, key: str, record: dict) -> None:
        """Append one finished run (``record`` as from :func:`record_to_json`)."""
        self._write({"key": key, "record": record})
        self.done[key] = record

    def close(self) -> None:
        self._f.close()


class FolderLock:
    """
    An exclusive lock on an output folder (``.benchmark.lock``, ``flock``):
    a second campaign writing the same folder is refused while the first runs.
    """

    def __init__(self, folder: str | Path):
        import fcntl

        self.path = Path(folder) / LOCK_NAME
        self._f = open(self.path, "a+")  # noqa: SIM115 - closed in release()
        try:
            fcntl.flock(self._f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._f.seek(0)
            who = self._f.read().strip() or "another process"
            self._f.close()
            raise BenchmarkError(
                f"output folder {str(folder)!r} is in use by another benchmark campaign "
                f"({who}); wait for it or choose another --out"
            ) from None
        self._f.seek(0)
        self._f.truncate()
        self._f.write(f"pid {os.getpid()} on {socket.gethostname()}\n")
        self._f.flush()

    def release(self) -> None:
        import fcntl

        if self._f.closed:
            return
        self._f.truncate(0)
        fcntl.flock(self._f.fileno(), fcntl.LOCK_UN)
        self._f.close()

    def __enter__(self) -> FolderLock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
