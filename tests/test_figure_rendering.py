"""Figures drawn by forked workers are the figures drawn here, and no worker outlives the call."""

from __future__ import annotations

import multiprocessing

import pytest

from mobman.figures import render_files
from mobman.report import _figures
from mobman.study import PLATFORMS, run_paper_study


@pytest.mark.filterwarnings("ignore::mobman.errors.SlipWarning")
def test_forked_workers_draw_the_same_images(robot):
    by = {p: run_paper_study(dt=0.05, platform=p, robot=robot) for p in PLATFORMS}
    here = render_files(_figures(by["feasible"], by, robot), workers=1)
    forked = render_files(_figures(by["feasible"], by, robot), workers=2)
    assert sorted(here) == sorted(forked) and len(here) == 16
    for name in here:
        if name.endswith(".png"):  # SVG carries its date
            assert here[name] == forked[name], name
    assert multiprocessing.active_children() == []
