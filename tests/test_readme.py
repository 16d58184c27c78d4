"""The README's code runs as printed: its Python blocks, and the bundled map its first command names."""

from __future__ import annotations

import re
import subprocess
import sys

from conftest import ROOT

README = (ROOT / "README.md").read_text()


def _run_blocks():
    """Each ```python block of the README run on its own, as a user pastes it: its stdout."""
    out = []
    for code in re.findall(r"```python\n(.*?)```", README, flags=re.S):
        res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, f"README block failed on its own:\n{code}\n{res.stderr}"
        out.append(res.stdout)
    return "".join(out)


def test_readme_python_blocks_run_and_print_what_the_readme_says():
    stdout = _run_blocks()
    assert "Exact solution" in stdout
    lines = stdout.splitlines()
    for stage in ("astar", "improved", "smoothed"):
        printed = next(ln for ln in lines if ln.startswith(stage))
        # the README shows the same lengths and turn counts (times vary)
        documented = next(ln for ln in README.splitlines() if ln.startswith(stage) and " m " in ln)
        assert printed.split("m")[0] == documented.split("m")[0], (printed, documented)
        assert printed.split()[3] == documented.split()[3]


def test_readme_setup_commands_are_the_ci_commands():
    block = re.search(r"```bash\n(.*?)```", README, flags=re.S).group(1).strip().splitlines()
    assert len(block) == 2
    assert block[0].startswith('pip install ".[test]" && ompl-improved-astar plan maps/')
    mapname = block[0].split("plan ")[1].split()[0]
    assert (ROOT / mapname).is_file()
    assert "pytest" in block[1]
