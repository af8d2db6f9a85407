"""What start-up loads: `mobman --help` and `mobman plan` leave the heavy packages alone; constraints/ stays generic.

Each check runs in a fresh interpreter and reads sys.modules, so it is exact on any machine (the wall times are
measured by benchmarks/startup.py).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("pinocchio", "matplotlib", "meshcat", "trimesh", "yourdfpy", "pyarrow", "dask", "scipy", "numba", "llvmlite",
         "rosbags", "yaml")
PLAN_ARGS = ["plan", "--start", "0", "--goal", "1", "--jmax", "1", "--amax", "1", "--vmax", "1"]


def _loaded_after(code: str) -> set[str]:
    """Top-level and dotted module names in sys.modules after running ``code`` in a fresh interpreter."""
    script = f"import contextlib, io, json, sys\n{code}\nprint(json.dumps(sorted(sys.modules)), file=sys.__stderr__)"
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, cwd=ROOT)
    return set(json.loads(proc.stderr.strip().splitlines()[-1]))


def _cli(argv: list[str]) -> str:
    return (
        "from mobman.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        f"        code = main({argv!r})\n"
        "    except SystemExit as exc:\n"
        "        code = exc.code\n"
        "assert code == 0, code"
    )


def _heavy(modules: set[str], names: tuple[str, ...]) -> list[str]:
    return sorted(m for m in modules if any(m == n or m.startswith(n + ".") for n in names))


@pytest.mark.parametrize("argv", [["--help"], ["plan", "--help"], ["paper", "--help"]])
def test_help_loads_no_heavy_package(argv):
    assert _heavy(_loaded_after(_cli(argv)), HEAVY) == []


def test_import_mobman_loads_no_heavy_package():
    assert _heavy(_loaded_after("import mobman"), (*HEAVY, "numpy")) == []


def test_plan_loads_neither_pinocchio_nor_plotting():
    loaded = _loaded_after(_cli(PLAN_ARGS))
    assert "mobman.trajectories.seven_segment" in loaded  # it did plan
    assert _heavy(loaded, HEAVY) == []  # SciPy neither: brentq is imported for prescribed durations only


def test_constraint_tests_run_without_mobman():
    """The constraint tests and conftest.py import mobman only inside fixtures these tests do not use."""
    code = (
        "import pytest\n"
        "code = pytest.main(['-q', '-p', 'no:cacheprovider', 'tests/constraints/test_constraints.py'])\n"
        "assert code == 0, code"
    )
    loaded = _loaded_after(code)
    assert "constraints" in loaded and _heavy(loaded, ("mobman",)) == []
