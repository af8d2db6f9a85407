"""The API reference builds from the docstrings (docs/build_api.py, pdoc) without the optional extras.

One build in a fresh interpreter in which Dask, rosbags, YAML, toppra, ruckig, Playwright, sympy and
hypothesis cannot be imported (what a user with only the docs extra lacks): it must exit 0 with no pdoc
warning (a module that cannot be imported or an annotation that cannot be read is one), and write a page
for every module of mobman and constraints, each holding its own docstring's first words.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HANG_GUARD = 1200  # [s]: the build takes about 20 CPU seconds; this long is a hang
ABSENT = ("dask", "distributed", "rosbags", "yaml", "toppra", "ruckig", "playwright", "sympy", "hypothesis")
BUILD = (
    "import runpy, sys\n"
    f"for name in {ABSENT!r}:\n"
    "    sys.modules[name] = None  # import raises ImportError, as if not installed\n"
    "sys.argv = ['docs/build_api.py', sys.argv[1]]\n"
    "runpy.run_path('docs/build_api.py', run_name='__main__')\n"
)


def _first_words(path: Path) -> str:
    """The first four words of a module's docstring, as pdoc writes them into its page (no markup)."""
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    return " ".join(re.sub(r"[^\w ]", " ", doc.split("\n")[0]).split()[:4])


def test_the_api_reference_builds_without_the_extras_and_has_every_module(tmp_path):
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        from build_api import LEFT_OUT, modules
    finally:
        sys.path.remove(str(ROOT / "docs"))
    out = tmp_path / "api"
    run = subprocess.run([sys.executable, "-c", BUILD, str(out)], cwd=ROOT, capture_output=True, text=True,
                         timeout=HANG_GUARD)  # fmt: skip
    assert run.returncode == 0, run.stderr[-3000:]
    assert "pdoc:" not in run.stderr, run.stderr
    names = modules()
    assert "mobman.dynamics.inverse" in names and "constraints.inverse" in names and "mobman.cli" in names
    assert not set(LEFT_OUT) & set(names)
    assert (out / "index.html").is_file()
    for name in names:
        page = out / (name.replace(".", "/") + ".html")
        assert page.is_file(), f"no page for {name}"
        source = ROOT / Path(*name.split("."))
        source = source / "__init__.py" if source.is_dir() else source.with_suffix(".py")
        words = _first_words(source)
        text = " ".join(re.sub(r"<[^>]+>|&\w+;|[^\w ]", " ", page.read_text(encoding="utf-8")).split())
        assert words in text, f"{name}'s page lacks its docstring ({words!r})"
    torques = (out / "mobman/dynamics/inverse.html").read_text(encoding="utf-8")
    assert "torques" in torques and "TorqueResult" in torques
