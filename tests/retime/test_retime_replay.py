"""A retimed motion is a motion: simulate replays it with tracking."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from mobman.cli import main
from mobman.files.results import read_csv
from mobman.robot.robot import load_robot
from tests.retime.test_retime_bases import GRID, MECANUM
from tests.support import base_urdfs as bu
from tests.support.cli_run import run_here
from tests.support.scenarios import EXAMPLES, QUIET, example_scenario, write_scenario
from tests.support.urdfs import write

REPLAY_TOL = 1e-3
"""[m, rad] The tracked replay of a retimed base against its plan (its coordinates; the wheels' rolled distance)."""
COARSE_REPLAY_TOL = 5e-3
"""The same for the steered base at grid 1000, 0.86 s of a bang-bang law in 45 samples: the replay interpolates
the sampled efforts (2.7e-3 rad measured on arm_3_joint, 1.2e-3 m rolled by a wheel; the paper's retimed replay
needs 2 ms samples for 1e-4 rad, test_a_retimed_motion_is_replayed_by_simulate_with_tracking)."""


def test_a_retimed_motion_is_replayed_by_simulate_with_tracking(tmp_path):
    scenario = example_scenario(tmp_path, "paper.toml")
    # sampled every 2 ms: the retimed law on the ground brakes at its friction limit, and a replay interpolates
    # the written samples, so at the example's 10 ms it deviates 6e-3 rad (9e-5 rad at 2 ms) from the plan
    scenario.write_text(scenario.read_text().replace("dt = 0.01", "dt = 0.002"))
    assert main(["retime", str(scenario), "--out", str(tmp_path / "r"), "--grid", "200"]) == 0
    assert (tmp_path / "r" / "result.json").exists()
    # --rtol 1e-6: the integration error stays far below the 1e-3 checked (the deviation, 1.20e-4, is the same
    # to three digits at 1e-8 and at the default 1e-10), at 55 % of 1e-8's CPU time; --max-seconds: a hang guard
    # (130 s wall at load 15 here)
    assert main(["simulate", str(tmp_path / "r" / "result.csv"), "--out", str(tmp_path / "sim"), "--track",
                 "400", "40", "--rtol", "1e-6", "--max-seconds", "1200"]) == 0  # fmt: skip
    sim = read_csv(tmp_path / "sim" / "simulated.csv", ("dev_theta_1",))
    assert max(np.max(np.abs(v)) for k, v in sim.items() if k.startswith("dev_")) < 1e-3


def _base_scenario(folder, kind: str):  # type: ignore[no-untyped-def]
    """(scenario, robot) of a base: the mecanum path of tests/retime/test_retime_bases.py on a mecanum base or
    on four powered off-centred casters (their swivels follow an ODE), or examples/pr2_casters.toml (four
    powered centred casters: steered wheels, each angle algebraic where its axis moves, held where it stands)."""
    if kind == "steered":
        source = EXAMPLES.parent / "urdf" / "pr2_like_casters.urdf"
        text = (EXAMPLES / "pr2_casters.toml").read_text().replace('"../urdf/pr2_like_casters.urdf"', repr(str(source)))
        return write_scenario(folder, text + QUIET, "steered.toml"), load_robot(source)
    if kind == "mecanum":
        urdf = write(folder, bu.mecanum_urdf(bu.Base()), "mecanum.urdf")
        text = MECANUM
    else:
        casters = bu.offset_caster_urdf(bu.Base(caster_offset=0.03, arm=False), powered=True)
        urdf = write(folder, casters, "casters.urdf")
        text = MECANUM.replace('robot = "mecanum.urdf"\nbase = "mecanum"', 'robot = "casters.urdf"')
        text = text[: text.index("[joints.arm_2_joint]")] + "[outputs]\nfigures = false\nanimation = false\n"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the roller angles are the default X arrangement's
        robot = load_robot(urdf, base=kind)
    return write_scenario(folder, text, f"{kind}.toml"), robot


@pytest.mark.parametrize("kind", ["mecanum", "caster", "steered"])
def test_a_retimed_base_is_simulated_viewed_and_exported_as_written(tmp_path, kind):
    """retime -> simulate, view and export on a mecanum, an off-centred caster and a steered (PR2-like) base,
    without --allow-inconsistent (each reads the file checking its angles against the integrals of their rates),
    and the tracked replay (forward dynamics of the written efforts) follows the plan (COARSE_REPLAY_TOL for the
    steered base).

    Before, the steered wheels' angles at the retimed motion's first and last samples (its platform at rest) were
    held from the next sample, 2-6e-4 rad off, and the file was refused (9.2e-4 rad against 4.4e-4 allowed); now
    every base angle is the path's at s(t). The casters' swivels, pulled round from rest, take their acceleration
    within milliseconds: on those exact samples the file check's rule erred by 2.3e-3 rad in the first step, and
    it now allows its own error (mobman.files.results.RULE_ERROR)."""
    scenario, robot = _base_scenario(tmp_path, kind)
    out = tmp_path / "r"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the roller angles are the default X arrangement's
        # the steered base at retime's default grid (1000), where its file was refused before (9.2e-4 rad
        # against 4.4e-4 allowed; at grid 80 it passed, 0.7 of the allowed)
        grid = () if kind == "steered" else ("--grid", GRID)
        done = run_here("retime", scenario, "--out", out, *grid)
    assert done.returncode == 0, done.stderr
    result = out / "result.csv"
    sim = run_here("simulate", result, "--out", tmp_path / "sim", "--track", "400", "40", "--rtol", "1e-8",
                   "--max-seconds", "600")  # fmt: skip
    assert sim.returncode == 0, sim.stderr
    tol = COARSE_REPLAY_TOL if kind == "steered" else REPLAY_TOL
    assert kind == "steered" or ("diverges" not in sim.stderr and "the tracked replay follows the plan" in sim.stdout)
    replay = read_csv(tmp_path / "sim" / "simulated.csv")
    coordinates = ("x_F", "y_F", "phi", *robot.arm_joints)
    assert max(float(np.max(np.abs(replay[f"dev_{name}"]))) for name in coordinates) < tol
    for wheel in robot.wheels:  # a wheel's angle as the distance it rolls: 6e-3 rad measured on the mecanum base
        assert float(np.max(np.abs(replay[f"dev_{wheel.joint}"]))) * wheel.radius < tol
    # the replay's platform against the plan's, read from the two files (not from the replay's dev_ columns)
    plan = read_csv(result, ("t", "x_F", "y_F", "phi"))
    for name in ("x_F", "y_F", "phi"):
        np.testing.assert_allclose(replay[name], plan[name], atol=tol)
    view = run_here("view", result, "--out", tmp_path / "view.html")
    assert view.returncode == 0, view.stderr
    export = run_here("export", result, "--out", tmp_path / "exported", "--format", "yaml")
    assert export.returncode == 0, export.stderr
    assert any((tmp_path / "exported").iterdir())
