"""Figures drawn by forked workers are the figures drawn here, and no worker outlives the call."""

from __future__ import annotations

import multiprocessing

import pytest

from mobman.paper.pages import _figures
from mobman.paper.study import PLATFORMS, run_paper_study
from mobman.report.drawing import WITH_SVG
from mobman.report.figures import render_files


@pytest.mark.filterwarnings("ignore::mobman.errors.SlipWarning")
def test_forked_workers_draw_the_same_images(robot):
    by = {p: run_paper_study(dt=0.05, platform=p, robot=robot) for p in PLATFORMS}
    here = render_files(_figures(by["feasible"], by), workers=1, kinds=WITH_SVG)
    forked = render_files(_figures(by["feasible"], by), workers=2, kinds=WITH_SVG)
    assert sorted(here) == sorted(forked) and len(here) == 16
    for name in here:  # the same bytes, SVG included (no date, fixed ids)
        assert here[name] == forked[name], name
    assert multiprocessing.active_children() == []


RACE = """
import os, signal, time
from matplotlib.figure import Figure
from mobman.report import figures

def handler(signum, frame):
    raise KeyboardInterrupt(signum)  # as mobman's CLI handler: it raises where the program is

signal.signal(signal.SIGTERM, handler)
signal.signal(signal.SIGHUP, handler)
os.register_at_fork(after_in_child=lambda: time.sleep(0.2))  # a slow worker start: the pool's SIGTERM comes first
fig = Figure()
fig.subplots().plot([0, 1])
for _ in range(3):
    with figures.rendering({"a": fig, "b": fig}, workers=2):
        pass  # left at once: the pool is terminated while its workers still start
print("done")
"""


def test_workers_ended_while_starting_end_quietly():
    """The pool's SIGTERM reaching a worker before its set-up never runs the handler it inherited."""
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", RACE], capture_output=True, text=True, timeout=60)
    assert (run.returncode, run.stdout, run.stderr) == (0, "done\n", "")


@pytest.mark.filterwarnings("ignore::mobman.errors.SlipWarning")
def test_workers_started_first_draw_the_recipes_as_drawn_here(robot):
    """Recipes handed to workers forked before the studies ran give the bytes of the figures drawn here."""
    from mobman.paper.pages import platform_recipes, study_recipes
    from mobman.report.drawing import drawing

    with drawing(workers=2, kinds=WITH_SVG) as early:
        by = {p: run_paper_study(dt=0.05, platform=p, robot=robot) for p in PLATFORMS}
        for recipe in study_recipes(by["feasible"]) + platform_recipes(by):
            early.draw(*recipe)
        forked = early.files()
    here = render_files(_figures(by["feasible"], by), workers=1, kinds=WITH_SVG)
    assert list(forked) == list(here) and len(here) == 16
    assert [name for name in here if here[name] != forked[name]] == []
    assert multiprocessing.active_children() == []


def test_torques_command_leaves_matplotlib_to_the_workers(tmp_path):
    """`mobman torques` draws its figures in workers that load matplotlib: the command's process never does."""
    import subprocess
    import sys

    from tests.cli.test_signals import SCENARIO

    (tmp_path / "s.toml").write_text(SCENARIO)
    script = (
        "import sys\nfrom mobman import cli\n"
        f"assert cli.main(['torques', {str(tmp_path / 's.toml')!r}, '--out', {str(tmp_path / 'out')!r}]) == 0\n"
        "print('matplotlib' in sys.modules, file=sys.stderr)\n"
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stderr.strip().splitlines()[-1] == "False"
    assert (tmp_path / "out" / "torques.png").stat().st_size > 0
    assert not (tmp_path / "out" / "torques.svg").exists()  # SVG on request only (--svg)
    assert 'href="torques.svg"' not in (tmp_path / "out" / "index.html").read_text(encoding="utf-8")


@pytest.mark.filterwarnings("ignore::mobman.errors.SlipWarning")
def test_ticks_remembered_while_drawing_give_the_bytes_of_ticks_computed_afresh(robot, monkeypatch):
    """The paper's figures (shared time axes, equal-aspect paths, legends beside, constrained layout resizing the
    axes between its passes) are the same PNG and SVG bytes whether each axis's ticks are computed once per view
    interval and axes box, or at every ask."""
    import contextlib

    from mobman.report import figures

    by = {p: run_paper_study(dt=0.05, platform=p, robot=robot) for p in PLATFORMS}
    remembered = render_files(_figures(by["feasible"], by), workers=1, kinds=WITH_SVG)
    monkeypatch.setattr(figures, "_ticks_remembered", contextlib.nullcontext)
    afresh = render_files(_figures(by["feasible"], by), workers=1, kinds=WITH_SVG)
    assert sorted(remembered) == sorted(afresh) and len(afresh) == 16
    for name in afresh:
        assert remembered[name] == afresh[name], name
