"""How a run ends as a process: a closed stdout pipe, an interrupt that names what it wrote."""

from __future__ import annotations

import subprocess
import sys


def test_a_reader_that_goes_away_ends_the_run_quietly():
    """`mobman info paper | head -1`: stdout's pipe closed before mobman writes; no BrokenPipeError traceback."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "mobman", "info", "paper"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    proc.stdout.close()  # the reader is gone before the first line
    err = proc.stderr.read().decode()
    proc.stderr.close()
    assert (proc.wait(timeout=120), err) == (128 + 13, "")  # 128 + SIGPIPE, as a shell reports a killed writer


def test_an_interrupted_run_names_what_it_wrote_in_a_bounded_line():
    """A sweep interrupted late keeps a part file per chunk: the line names the count, not every file."""
    from mobman.cli import _written

    assert _written([]) == "nothing written"
    assert _written(["a/x", "a/y"]) == "wrote only a/x, a/y"
    parts = [f".out.sweep-parts/part-{k:05d}.parquet" for k in range(400)]
    assert _written(parts) == (
        "wrote only 400 files: .out.sweep-parts/part-00000.parquet, .out.sweep-parts/part-00001.parquet, ..., "
        ".out.sweep-parts/part-00399.parquet"
    )
