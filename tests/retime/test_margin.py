"""mobman retime --margin: the fraction of the URDF limits, in (0, 1], and bounded by the sample budget."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from tests.support.cli_run import run

ROOT = Path(__file__).resolve().parents[2]


EXAMPLES = ROOT / "examples"


def test_a_margin_beyond_the_urdf_limits_is_refused(tmp_path, capsys):
    out = tmp_path / "fast"
    done = run(capsys, "retime", str(EXAMPLES / "paper.toml"), "--out", str(out), "--grid", "50", "--margin", "1e9")
    assert done.returncode == 2  # was 0, with a retimed motion of two samples
    assert done.stderr.splitlines() == [
        "mobman: error: margin must be a positive number at most 1 (0 < margin <= 1: the fraction of the URDF "
        "effort and velocity limits the retimed motion may use), got 1000000000.0"
    ]
    assert not out.exists()


def test_the_margin_range_ends_at_one(robot):
    from mobman.retime import RetimeError, urdf_limits

    model = robot.model
    urdf_effort = [model.effortLimit[model.joints[model.getJointId(n)].idx_v] for n in robot.actuators]
    assert urdf_limits(robot, 1.0).effort.tolist() == urdf_effort  # the URDF's own limits: allowed
    for margin in (float(np.nextafter(1.0, 2.0)), 2.0, 0.0, -0.5, math.inf, math.nan, True):
        with pytest.raises(RetimeError, match=r"0 < margin <= 1"):
            urdf_limits(robot, margin)


def test_a_small_margin_is_refused_by_the_sample_budget_before_it_is_sampled(tmp_path, capsys):
    out = tmp_path / "slow"
    done = run(capsys, "retime", str(EXAMPLES / "paper.toml"), "--out", str(out), "--grid", "50", "--margin", "0.01",
               "--max-samples", "1000")  # fmt: skip
    assert done.returncode == 2  # was 0: --max-samples bounded the scenario's 351 samples, not the retimed ones
    (line,) = done.stderr.splitlines()
    assert re.fullmatch(r"mobman: error: this needs \S+ retimed motion samples, more than the limit of 1000 "
                        r"\(raise it with --max-samples\)", line), line  # fmt: skip
    assert not out.exists()
