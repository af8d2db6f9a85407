"""The command line's last words: nobody else's lines before mobman's, and a signal landing as a run completes
still ends it with its one line and 128 + signal (issue 24, messages)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np

import mobman.cli
from mobman.cli import main
from tests.support.cli_run import run

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = """[time]
duration = 3.0
dt = 0.1
[outputs]
figures = true
animation = false
[joints.joint_1]
type = "soft_motion"
goal = 0.5
jmax = 1.0
amax = 1.0
vmax = 1.0
"""


def test_matplotlib_says_nothing_when_home_cannot_be_written(tmp_path):
    """HOME a file: matplotlib cannot make its folders and would print two lines of its own before mobman's."""
    (tmp_path / "home").write_text("not a folder")
    (tmp_path / "s.toml").write_text(SCENARIO)
    env = {k: v for k, v in os.environ.items() if k not in ("MPLCONFIGDIR", "XDG_CONFIG_HOME", "XDG_CACHE_HOME")}
    env.update(HOME=str(tmp_path / "home"), PYTHONPATH=str(ROOT))
    with subprocess.Popen([sys.executable, "-m", "mobman", "torques", str(tmp_path / "s.toml"), "--out",
                           str(tmp_path / "out")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          env=env) as proc:  # fmt: skip
        _, stderr = proc.communicate(timeout=300)  # a hang guard
    assert proc.returncode == 0, stderr
    assert stderr == "", stderr  # was "mkdir -p failed ..." and "Matplotlib created a temporary ..."
    assert (tmp_path / "out" / "torques.png").stat().st_size > 1000
    # its temporary matplotlib folder goes with it (other processes' folders may be there: CompletedProcess had no
    # pid, so this line raised AttributeError whenever one was)
    assert not [p for p in Path("/tmp").glob("mobman-matplotlib-*") if str(proc.pid) in p.name]


def test_a_signal_as_the_run_completes_is_one_line_and_128_plus_signal(tmp_path, capsys, monkeypatch):
    """SIGTERM once the outputs are written, before the process ends: one line, 143, the outputs whole."""
    finishing = mobman.cli._finishing

    def then_a_signal(handlers):
        finishing(handlers)
        os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(mobman.cli, "_finishing", then_a_signal)
    (tmp_path / "s.toml").write_text(SCENARIO.replace("figures = true", "figures = false"))
    done = run(capsys, "torques", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"))
    assert done.returncode == 128 + signal.SIGTERM
    lines = done.stderr.splitlines()
    assert lines == ["mobman: interrupted (SIGTERM) as the run ended; its outputs are complete"], done.stderr
    t = np.loadtxt(tmp_path / "out" / "result.csv", delimiter=",", skiprows=1)[:, 0]
    assert len(t) == 31 and t[-1] == 3.0
    assert signal.getsignal(signal.SIGTERM) is not mobman.cli._raise_terminated  # put back after the run


def test_a_signal_while_working_still_interrupts(tmp_path, capsys, monkeypatch):
    import mobman.dynamics.inverse

    solve = mobman.dynamics.inverse.torques

    def interrupted(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGHUP)
        return solve(*args, **kwargs)

    monkeypatch.setattr(mobman.dynamics.inverse, "torques", interrupted)
    (tmp_path / "s.toml").write_text(SCENARIO)
    assert main(["torques", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out")]) == 128 + signal.SIGHUP
    assert "interrupted (SIGHUP); nothing written" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


PLAN = ["plan", "--start", "0", "--goal", "1", "--jmax", "1", "--amax", "1", "--vmax", "1"]


def test_argparse_and_mobman_errors_read_alike(capsys):
    """One form for every error (issue 24, leftover 3): argparse's own said "mobman plan: error: argument ..."
    where mobman's say "mobman: error: ...". Both are one line, status 2, "mobman: error: " first."""
    refusals = {
        "argparse, a bad number": [*PLAN[:4], "x", *PLAN[5:]],
        "argparse, an unknown command": ["plann"],
        "argparse, a missing option": ["plan", "--start", "0"],
        "argparse, a bad choice": ["torques", "s.toml", "--out", "o", "--smoothing", "lowess"],
        "mobman, after parsing": ["plan", "--start", "0", "0", *PLAN[3:]],
    }
    for what, argv in refusals.items():
        done = run(capsys, *argv)
        lines = done.stderr.splitlines()
        assert done.returncode == 2 and len(lines) == 1, (what, done.stderr)
        assert lines[0].startswith("mobman: error: "), (what, lines[0])
    assert "(see mobman plan --help)" in run(capsys, *PLAN[:4], "x", *PLAN[5:]).stderr  # the command still named


def test_an_unwritable_planner_cache_is_one_line_naming_the_folder_once(tmp_path):
    """`mobman compile` where the cache folder cannot be made (its parent is a file): the line said "the planner
    was not compiled: the planner was not compiled: cannot write ..." (leftover 4); now once, naming the folder
    and the variables that choose it."""
    (tmp_path / "file").write_text("not a folder")
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "MOBMAN_PLANNER")}
    env.update(MOBMAN_CACHE_DIR=str(tmp_path / "file" / "cache"), PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", "mobman", "compile"], capture_output=True, text=True, env=env,
                          timeout=300)  # fmt: skip (a hang guard)
    lines = proc.stderr.splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert lines[0].count("the planner was not compiled") == 1, lines[0]
    assert f"cannot write {tmp_path / 'file' / 'cache'}" in lines[0] and "$MOBMAN_CACHE_DIR" in lines[0], lines[0]


def test_an_interrupt_that_escaped_an_extensions_python_still_ends_with_130(tmp_path):
    """SIGINT landing while an extension module runs Python through PyRun_String (some do while they import) left
    CPython's "unhandled KeyboardInterrupt" note set: mobman caught the interrupt, said its line and chose 130, and
    the interpreter then killed itself by SIGINT at exit (status -2, no line of its own: 2 of the attack's 24
    interrupted runs, 12 of 32 runs of export interrupted at 1-2 s). Here the note is set the way the extension
    set it."""
    code = (
        "import ctypes, sys\n"
        "import mobman.cli as cli\n"
        "def interrupted(args):\n"
        "    ctypes.pythonapi.PyRun_SimpleString(b'raise KeyboardInterrupt')\n"
        "    raise KeyboardInterrupt\n"
        "cli._cmd_info = interrupted\n"
        "sys.exit(cli.main(['info', 'paper']))\n"
    )
    (tmp_path / "interrupted_info.py").write_text(code)  # run with -m, as the console script runs: python -c exits
    env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{tmp_path}"}  # another way, past the note
    proc = subprocess.run([sys.executable, "-m", "interrupted_info"], capture_output=True, text=True, env=env,
                          timeout=300)  # fmt: skip (a hang guard)
    assert proc.returncode == 130, (proc.returncode, proc.stderr[-500:])
    assert proc.stderr.splitlines()[-1] == "mobman: interrupted (SIGINT); nothing written", proc.stderr[-500:]


def test_a_long_value_is_shown_by_its_start_and_its_end():
    """A long path keeps its file name in a message (the start alone lost it under a deep temporary folder)."""
    from mobman.errors import MAX_SHOWN, shown

    path = "/tmp/" + "deep/" * 40 + "a\0b.csv"
    text = shown(path)
    assert len(text) < MAX_SHOWN + 25
    assert text.startswith("'/tmp/deep/") and "a\\x00b.csv'" in text and f"({len(repr(path))} characters)" in text
    assert shown("short") == "'short'"
