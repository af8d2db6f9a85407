"""Run the command line in-process (``mobman.cli.main``) or, for the smoke tests, in a fresh process."""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import pytest


@dataclass(frozen=True)
class Run:
    """What a run of ``mobman ARGV`` gave: its exit status and what it printed."""

    returncode: int
    stdout: str
    stderr: str


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> Run:
    """``mobman ARGV`` in this process: argparse's refusals (SystemExit) give their status like the console script.

    Any other exception is not caught: it fails the test, as a traceback would fail a user.
    """
    capsys.readouterr()  # drop what the test printed before
    code = _status(list(argv))
    captured = capsys.readouterr()
    return Run(code, captured.out, captured.err)


def run_here(*argv: object) -> Run:
    """``mobman ARGV`` in this process, what it prints caught here (also in module fixtures, which have no capsys).

    Arguments are passed as ``str(arg)`` (paths welcome); an exception is not caught, as in ``run``.
    """
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = _status([str(arg) for arg in argv])
    return Run(code, out.getvalue(), err.getvalue())


def _status(argv: list[str]) -> int:
    """The exit status of ``mobman.cli.main(argv)``; argparse's refusals (SystemExit) give theirs."""
    from mobman.cli import main

    try:
        return main(argv)
    except SystemExit as exc:
        return 0 if exc.code is None else exc.code if isinstance(exc.code, int) else 1


def run_process(argv: Sequence[str]) -> Run:
    """``python -m mobman ARGV`` in a fresh interpreter (for the one smoke test per subcommand)."""
    proc = subprocess.run([sys.executable, "-m", "mobman", *argv], capture_output=True, text=True, check=False,
                          timeout=600)  # fmt: skip
    return Run(proc.returncode, proc.stdout, proc.stderr)
