"""The figure workers (mobman.report.drawing): the first loads matplotlib and forks the others; every one of
them ends with the block, a recipe's exception reaches the caller, and a worker that dies is said, not waited
for."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest
from matplotlib.figure import Figure

from mobman.report.drawing import PainterDied, drawing

HANG_GUARD = 60.0  # [s] (a figure takes well under a second)


def pid_figure(path: str) -> Figure:
    """A small figure; writes the pid of the process drawing it to ``path`` (one line per figure)."""
    with open(path, "a", encoding="utf-8") as f:
        f.write(f"{os.getpid()}\n")
    fig = Figure(figsize=(2, 2))
    fig.subplots().plot([0, 1], [1, 0])
    return fig


def failing_figure() -> Figure:
    raise ValueError("no data for this figure")


def dying_figure() -> Figure:
    os.kill(os.getpid(), signal.SIGKILL)  # as the out-of-memory killer would
    raise AssertionError("unreachable")


def _gone(pid: int) -> bool:
    """The process has ended (no entry in /proc, or only its zombie)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return True
    return state in ("Z", "X")


def test_every_worker_draws_and_ends_with_the_block(tmp_path):
    record = tmp_path / "pids.txt"
    with drawing(workers=3) as figures:
        for k in range(9):
            figures.draw(f"f{k}", f"{__name__}:pid_figure", (str(record),))
        files = figures.files()
    assert sorted(files) == sorted(f"f{k}.png" for k in range(9))
    assert all(content.startswith(b"\x89PNG") for content in files.values())
    pids = {int(line) for line in record.read_text().split()}
    assert os.getpid() not in pids and 1 <= len(pids) <= 3
    deadline = time.monotonic() + HANG_GUARD
    while not all(_gone(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert [pid for pid in pids if not _gone(pid)] == []


def test_every_worker_ends_when_the_block_is_left_by_an_exception(tmp_path):
    record = tmp_path / "pids.txt"
    with pytest.raises(KeyError), drawing(workers=3) as figures:
        for k in range(6):
            figures.draw(f"f{k}", f"{__name__}:pid_figure", (str(record),))
        deadline = time.monotonic() + HANG_GUARD
        while len(record.read_text().split() if record.exists() else []) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)  # (figures under way)
        raise KeyError("the command failed while the figures were drawn")
    pids = {int(line) for line in record.read_text().split()}
    deadline = time.monotonic() + HANG_GUARD
    while not all(_gone(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert pids and [pid for pid in pids if not _gone(pid)] == []


def test_a_recipe_that_raises_raises_here():
    with pytest.raises(ValueError, match="no data for this figure"), drawing(workers=2) as figures:
        figures.draw("bad", f"{__name__}:failing_figure")
        figures.files()


def test_a_worker_that_dies_is_said_not_waited_for():
    start = time.monotonic()
    with pytest.raises(PainterDied, match="figure worker ended"), drawing(workers=2) as figures:
        figures.draw("dies", f"{__name__}:dying_figure")
        figures.files()
    assert time.monotonic() - start < HANG_GUARD
