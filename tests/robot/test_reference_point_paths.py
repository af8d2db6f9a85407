"""A reference point ahead of the axle: TIAGo follows waypoints without slip."""

from __future__ import annotations

import numpy as np
import pytest

from mobman.cli import main
from tests.support.scenarios import QUIET, write_scenario

SLIP_TOL = 1e-12  # [m/s]


def test_tiago_follows_waypoints_with_f_ahead_of_the_axle(tmp_path):
    text = (
        'robot = "tiago_no_hand"\nreference_offset = 0.2\n[time]\nduration = 4.0\ndt = 0.02\n[platform]\n'
        'type = "waypoints"\npoints = [[0.0, 0.0, 0.0], [2.0, 0.5, 0.2], [4.0, 1.0, 0.6]]\n' + QUIET
    )
    from mobman.dynamics.inverse import torques
    from mobman.files.scenario import load_scenario

    scenario = load_scenario(write_scenario(tmp_path, text))
    assert scenario.robot.reference_offset == pytest.approx(0.2, abs=1e-15)
    result = torques(scenario.robot, scenario.motion())
    assert result.max_residual[0] < SLIP_TOL
    np.testing.assert_allclose(result.motion.q[-1, :2], [1.0, 0.6], atol=1e-12)  # F reached the last waypoint
    assert main(["torques", str(write_scenario(tmp_path, text)), "--out", str(tmp_path / "o"), "--strict"]) == 0
