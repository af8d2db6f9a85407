"""Recorded runs (--bag, [source]) on bases that are not a differential drive: refused with the reason before the
bag is opened (the code before refused only after reading the whole bag)."""

from __future__ import annotations

import warnings

import pytest

from mobman.errors import ScenarioError
from mobman.robot.robot import load_robot
from mobman.ros.recording import BagSource, load_recording
from tests.support import base_urdfs as bu
from tests.support.urdfs import write


@pytest.mark.parametrize("text, kind, why", [
    (bu.skid_steer_urdf(), "skid_steer", "their wheels slide sideways"),
    (bu.mecanum_urdf(), "mecanum", "wrong for a base that moves sideways"),
])  # fmt: skip
def test_a_recorded_run_of_another_base_is_refused_before_the_bag_is_read(tmp_path, text, kind, why):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(write(tmp_path, text), base=kind)
    missing = tmp_path / "no_such_bag"  # reading it would fail with another message: the refusal comes first
    with pytest.raises(ScenarioError, match=f"do not support {kind} bases.*{why}"):
        load_recording(BagSource(missing), robot)
