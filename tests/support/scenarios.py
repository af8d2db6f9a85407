"""Scenario files shared by tests of different parts."""

from __future__ import annotations

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

UNICYCLE_ARC = """[time]
duration = 3.0
dt = 0.03
[platform]
type = "unicycle"
speed = [0.0, 0.2]
turn_rate = [0.0, 0.1]
[joints.joint_1]
type = "soft_motion"
goal = 0.5
jmax = 1.0
amax = 1.0
vmax = 1.0
"""
"""The paper's robot on a unicycle arc with one soft-motion joint: 3 s at 0.03 s, figures and animation on."""

QUIET = "\n[outputs]\nfigures = false\nanimation = false\n"
"""Appended to a scenario: no figures and no animation (the tests that need neither run faster)."""


def write_scenario(folder: Path, text: str, name: str = "s.toml") -> Path:
    """``text`` written as the scenario file ``folder/name``."""
    path = folder / name
    path.write_text(text)
    return path


def example_scenario(folder: Path, name: str, extra: str = QUIET) -> Path:
    """A copy of ``examples/name`` in ``folder`` with ``extra`` appended."""
    return write_scenario(folder, (EXAMPLES / name).read_text() + extra, name)
