"""A robot of wheels only, without visuals, is animated and viewed."""

from __future__ import annotations

from pathlib import Path

from mobman.cli import main
from tests.support.scenarios import write_scenario

ROOT = Path(__file__).resolve().parents[2]


def test_a_robot_with_wheels_only_and_no_visuals_is_animated_and_viewed(tmp_path):
    urdf = ROOT / "tests" / "data" / "wheels_only.urdf"  # two wheels, no arm, collision shapes only
    text = (f'robot = "{urdf}"\nreference_offset = 0.2\n[time]\nduration = 2.0\ndt = 0.02\n[platform]\n'
            'type = "unicycle"\nspeed = [0.0, 0.2]\nturn_rate = [0.1]\n')  # fmt: skip
    assert main(["torques", str(write_scenario(tmp_path, text)), "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "animation.html").stat().st_size > 100_000
    assert main(["view", str(tmp_path / "o" / "result.csv"), "--out", str(tmp_path / "v.html")]) == 0
