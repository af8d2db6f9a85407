"""An unknown joint of the paper's robot gets a hint: its symbol, or the closest name."""

from __future__ import annotations

import pytest

from tests.support.cli_run import run

QUIET_PAPER = "[time]\nduration = 1.0\ndt = 0.1\n[outputs]\nfigures = false\nanimation = false\n"


SYMBOL_HINT = "; {0} is the paper's symbol (and result-file column) of joint {1!r}: write [joints.{1}]"


@pytest.mark.parametrize(
    ("joint", "hint"),
    [
        ("theta_1", SYMBOL_HINT.format("theta_1", "joint_1")),
        ("theta_2", SYMBOL_HINT.format("theta_2", "joint_2")),
        ("elbow", "; its arm joints are joint_1, joint_2"),
        ("wheel_left_joint", "; it is a driven wheel: its motion follows from the platform's (Eq. (2))"),
        ("jiont_2", "; did you mean 'joint_2'?"),
    ],
)
def test_an_unknown_joint_of_the_paper_robot_gets_a_hint(tmp_path, capsys, joint, hint):
    path = tmp_path / "s.toml"
    path.write_text(QUIET_PAPER + f'[joints.{joint}]\ntype = "poly5"\ngoal = [0.3]\n')
    done = run(capsys, "torques", str(path), "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    expected = f"mobman: error: joints.{joint}: paper_mobile_manipulator has no actuated joint {joint!r}{hint}"
    assert done.stderr.splitlines() == [expected]
    assert not (tmp_path / "out").exists()
