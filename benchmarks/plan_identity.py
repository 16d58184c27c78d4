"""
The results of :func:`pipeline.plan` bit for bit: dump or compare ``PlanResult.to_dict()``
(times dropped) on the 10 longest problems of every shared Moving AI map and ``maps/paper40.map``,
for the default options, the paper's A*, pruning "repeat" and "taut", corner cutting and a
clearance checker with a robot radius.

    python benchmarks/plan_identity.py --dump before.pkl      # on the code before a change
    python benchmarks/plan_identity.py --compare before.pkl   # after it: exit 1 on any difference
    python benchmarks/plan_identity.py --compare before.pkl --ignore-checks

Floats are compared bit for bit (``float.hex``), paths included. ``--ignore-checks`` leaves the
``checks`` fields (segment walks, a diagnostic) out of the comparison, and reports how their sum changed.
"""

from __future__ import annotations

import argparse
import pickle
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from pipeline import DATA, problems  # noqa: E402  (benchmarks/pipeline.py)

from ompl_improved_astar.checkers import GridSegmentChecker  # noqa: E402
from ompl_improved_astar.pipeline import plan  # noqa: E402

VARIANTS = {
    "default": {},
    "astar": {"algorithm": "astar"},
    "repeat": {"pruning": "repeat"},
    "taut": {"pruning": "taut"},
    "cut": {"algorithm": "astar", "corner_cutting": True},
}


def _plain(v: object) -> object:
    if isinstance(v, float):
        return v.hex()
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items() if k != "time_s"}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _without_checks(v: object) -> object:
    if isinstance(v, dict):
        return {k: _without_checks(x) for k, x in v.items() if k != "checks"}
    if isinstance(v, list):
        return [_without_checks(x) for x in v]
    return v


def _checks(v: object) -> int:
    """The sum of the `checks` fields in a result."""
    if isinstance(v, dict):
        return sum(x if k == "checks" and isinstance(x, int) else _checks(x) for k, x in v.items())
    if isinstance(v, list):
        return sum(_checks(x) for x in v)
    return 0


def results() -> dict:
    names = sorted(p.stem for p in DATA.glob("*.map")) + ["paper40"]
    out = {}
    for name in names:
        grid, probs = problems(name, 10)
        for i, (s, g, c) in enumerate(probs):
            for label, opts in VARIANTS.items():
                out[(name, i, label)] = _plain(plan(grid, s, g, cells=c, **opts).to_dict())
            # a clearance checker of the (here: same) raw map and a robot radius
            raw = GridSegmentChecker(grid)
            out[(name, i, "radius")] = _plain(plan(grid, s, g, cells=c, clearance_checker=raw, radius=0.3).to_dict())
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--dump", type=Path)
    ap.add_argument("--compare", type=Path)
    ap.add_argument("--ignore-checks", action="store_true",
                    help="compare everything but the `checks` fields (their totals are printed)")
    args = ap.parse_args(argv)
    res = results()
    if args.dump:
        args.dump.write_bytes(pickle.dumps(res))
        print(f"{len(res)} results written")
    if args.compare:
        ref = pickle.loads(args.compare.read_bytes())
        if args.ignore_checks:
            before, after = sum(_checks(v) for v in ref.values()), sum(_checks(v) for v in res.values())
            print(f"checks (left out of the comparison): {before} before, {after} now")
            ref = {k: _without_checks(v) for k, v in ref.items()}
            res = {k: _without_checks(v) for k, v in res.items()}
        bad = [k for k in ref if ref[k] != res.get(k)]
        print(f"{len(ref)} results compared, {len(bad)} differ")
        for k in bad[:20]:
            a, b = ref[k], res.get(k)
            diff = [(st, key) for st in a if isinstance(a[st], dict) for key in a[st]
                    if b is None or a[st][key] != b.get(st, {}).get(key)]
            print(" ", k, diff[:8])
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
