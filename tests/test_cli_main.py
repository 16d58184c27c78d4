"""cli.main(argv) called from Python returns its exit code, even with ompl loaded.

(It used to ``os._exit`` whenever ompl was imported, which silently ended a pytest
session in the middle with exit status 0; hence a subprocess here.)
"""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """\
import contextlib, io, json
import ompl.base
from ompl_improved_astar.cli import main
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    code = main(["plan", "paper40", "--json"])
print("returned", code, json.loads(buf.getvalue())["found"])
"""


def test_main_with_argv_returns_even_when_ompl_is_loaded() -> None:
    # the package as installed (a fresh clone's src/ holds no compiled core)
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("returned 0 True"), proc.stdout + proc.stderr
