"""The README's two commands, as a new user runs them."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / ".ci"))
from readme_command import command  # noqa: E402

IGNORE = shutil.ignore_patterns(
    ".git",
    ".venv",
    "__pycache__",
    "*.egg-info",
    ".pytest_cache",
    ".hypothesis",
    "paper-results",
    "build",
    ".ruff_cache",
    ".mypy_cache",
)


def test_readme_opens_with_the_main_then_the_test_command():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    main_at, test_at = text.index("<!-- main-command -->"), text.index("<!-- test-command -->")
    assert main_at < test_at
    assert text.count("```") >= 4 and text.index("```") > main_at  # no code block before the main command
    assert "mobman paper" in command("main")
    assert "pytest" in command("test")


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "readme_command.py test" in ci
    assert "set -euo pipefail" in ci
    out = subprocess.run(
        [sys.executable, str(ROOT / ".ci" / "readme_command.py"), "test"], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert out == command("test")


@pytest.mark.slow
def test_main_command_on_a_fresh_checkout(tmp_path):
    """Copy the sources, run the README's first command there in a new venv, check what it leaves.

    (The test command is what CI runs in its own fresh venv, so it is not run again from here.)
    """
    work = tmp_path / "mobman"
    shutil.copytree(ROOT, work, ignore=IGNORE)
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    # pip byte-compiles none of the 6,000 files it installs (10 of the install's 60 s of CPU): the run compiles
    # what it imports; what is installed, and from where, is the README's
    env["PIP_NO_COMPILE"] = "1"
    proc = subprocess.run(
        ["bash", "-euo", "pipefail", "-c", command("main")],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        check=False,
        timeout=1200,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    for name, size in (("soft_motion.csv", 100_000), ("poly7.csv", 100_000), ("summary.txt", 500)):
        assert (work / "paper-results" / name).stat().st_size > size
    assert "tau_r" in proc.stdout and "3.1748" in proc.stdout
    assert "violates the no-slip constraint" in proc.stderr
