"""The figure workers (mobman.report.drawing): the first loads matplotlib and forks the others; every one of
them ends with the block, a recipe's exception reaches the caller, and a worker that dies is said, not waited
for.

Each case runs in a fresh process: drawing() forks only from a process without other threads (a test
process may run some: a Dask client's, say), and a worker killed here must not be this process.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

HANG_GUARD = 120.0  # [s] (each case takes a few seconds, matplotlib's import included)

SCRIPT = r"""
import json, os, signal, sys, time
from matplotlib.figure import Figure
from mobman.report.drawing import PainterDied, drawing

record = sys.argv[2]

def pid_figure():
    with open(record, "a", encoding="utf-8") as f:
        f.write(f"{os.getpid()}\n")
    fig = Figure(figsize=(2, 2))
    fig.subplots().plot([0, 1], [1, 0])
    return fig

def failing_figure():
    raise ValueError("no data for this figure")

def dying_figure():
    os.kill(os.getpid(), signal.SIGKILL)  # as the out-of-memory killer would

case, out = sys.argv[1], {"parent": os.getpid()}
if case == "draw":
    with drawing(workers=3) as figures:
        for k in range(9):
            figures.draw(f"f{k}", "__main__:pid_figure")
        files = figures.files()
    out["files"] = sorted(files)
    out["png"] = all(content.startswith(b"\x89PNG") for content in files.values())
elif case == "exception":
    try:
        with drawing(workers=3) as figures:
            for k in range(6):
                figures.draw(f"f{k}", "__main__:pid_figure")
            while len(open(record).read().split() if os.path.exists(record) else []) < 2:
                time.sleep(0.05)  # (figures under way)
            raise KeyError("the command failed while the figures were drawn")
    except KeyError as exc:
        out["raised"] = str(exc)
else:
    try:
        with drawing(workers=2) as figures:
            figures.draw("f", "__main__:failing_figure" if case == "raises" else "__main__:dying_figure")
            figures.files()
    except Exception as exc:
        out["raised"] = f"{type(exc).__name__}: {exc}"
print(json.dumps(out))
"""


def _gone(pid: int) -> bool:
    """The process has ended (no entry in /proc, or only its zombie)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return True
    return state in ("Z", "X")


def _run(case: str, tmp_path: Path) -> tuple[dict, set[int]]:
    record = tmp_path / f"{case}.pids"
    run = subprocess.run([sys.executable, "-c", SCRIPT, case, str(record)], capture_output=True, text=True,
                         timeout=HANG_GUARD)  # fmt: skip
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout.strip().splitlines()[-1])
    pids = {int(line) for line in record.read_text().split()} if record.exists() else set()
    deadline = time.monotonic() + HANG_GUARD
    while not all(_gone(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return out, pids


def test_every_worker_draws_and_ends_with_the_block(tmp_path):
    out, pids = _run("draw", tmp_path)
    assert out["files"] == sorted(f"f{k}.png" for k in range(9)) and out["png"]
    assert out["parent"] not in pids and 1 <= len(pids) <= 3  # drawn by workers, not by the command
    assert [pid for pid in pids if not _gone(pid)] == []


def test_every_worker_ends_when_the_block_is_left_by_an_exception(tmp_path):
    out, pids = _run("exception", tmp_path)
    assert "the command failed" in out["raised"]
    assert pids and out["parent"] not in pids
    assert [pid for pid in pids if not _gone(pid)] == []


@pytest.mark.parametrize(
    ("case", "expected"),
    [("raises", "ValueError: no data for this figure"), ("dies", "PainterDied: a figure worker ended")],
)
def test_a_recipe_that_raises_or_a_worker_that_dies_is_said_here(tmp_path, case, expected):
    out, _ = _run(case, tmp_path)
    assert out["raised"].startswith(expected), out
