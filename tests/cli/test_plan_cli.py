"""mobman plan: duration and segments, JSON, CSV samples, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mobman.files.results import read_csv
from tests.support import ruckig_reference as rk
from tests.support.cli_run import Run, run, run_process

PAPER_CASE = ("--start", "0", "0", "--goal", "0.5", "0.5", "--jmax", "0.5", "--amax", "0.75", "--vmax", "1")


@pytest.fixture
def plan(capsys):
    """``mobman plan ARGS`` in this process."""

    def plan(*args: str) -> Run:
        return run(capsys, "plan", *args)

    return plan


def _prints_the_paper_case(proc: Run) -> None:
    assert proc.returncode == 0, proc.stderr
    assert "duration 3.174802104 s" in proc.stdout
    assert proc.stdout.count("0.793701 0 0.793701 0 0.793701 0 0.793701") == 2


def test_paper_case_prints_duration_and_segments(plan):
    _prints_the_paper_case(plan(*PAPER_CASE))


def test_smoke_plan_in_a_fresh_process():
    """The one subprocess run of plan: the paper case, as a user types it."""
    proc = run_process(["plan", *PAPER_CASE])
    _prints_the_paper_case(proc)
    assert proc.stderr == ""


def test_json_matches_ruckig_with_boundary_states(plan):
    proc = plan("--start", "0", "--goal", "1.5", "--jmax", "2", "--amax", "1", "--vmax", "0.8",
                "--v0", "0.3", "--a0", "-0.2", "--vf", "-0.1", "--af", "0.1", "--json")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["duration"] == pytest.approx(rk.duration(0, 0.3, -0.2, 1.5, -0.1, 0.1, 2, 1, 0.8), rel=1e-8)
    assert len(out["segment_durations"][0]) == 7 and len(out["segment_jerks"][0]) == 7


def test_independent_axes_and_csv(plan, tmp_path):
    csv = tmp_path / "plan.csv"
    proc = plan("--start", "0", "0", "--goal", "1", "3", "--jmax", "1", "--amax", "1", "--vmax", "1",
                "--independent", "--json", "--csv", str(csv), "--dt", "0.05")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["durations"][0] < out["durations"][1]
    cols = read_csv(csv, ("t", "axis_1", "axis_1_dot", "axis_1_ddot", "axis_1_dddot", "axis_2"))
    assert cols["t"][-1] == pytest.approx(out["duration"])
    assert cols["axis_2"][-1] == pytest.approx(3.0, abs=1e-9)
    np.testing.assert_allclose(np.diff(cols["t"][:-1]), 0.05, atol=1e-12)


def test_duration_option(plan):
    proc = plan("--start", "0", "--goal", "1", "--jmax", "1", "--amax", "1", "--vmax", "1", "--duration", "7",
                "--json")  # fmt: skip
    assert json.loads(proc.stdout)["duration"] == pytest.approx(7.0)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--jmax", "0", "--amax", "1", "--vmax", "1"], "jmax must be positive"),
        (["--jmax", "1", "--amax", "1", "--vmax", "nan"], "must be finite"),
        (["--jmax", "1", "--amax", "1", "--vmax", "1", "--v0", "3"], "v0=3 is outside the limit vmax=1"),
        (["--jmax", "1", "--amax", "1", "--vmax", "1", "--duration", "1"], "shorter than the minimum"),
        (["--jmax", "1", "2", "3", "--amax", "1", "--vmax", "1"], "--jmax gives 3 values for 1 axis: give one value"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(plan, args, message, tmp_path):
    csv = tmp_path / "x.csv"
    proc = plan("--start", "0", "--goal", "1", *args, "--csv", str(csv))  # in-process: an exception fails the test
    assert proc.returncode == 2
    assert message in proc.stderr and "Traceback" not in proc.stderr
    assert not csv.exists()



LIMITS = ("--jmax", "1", "--amax", "1")


@pytest.mark.parametrize(
    "args, words",
    [
        (("--start", "1e308", "--goal", "-1e308", *LIMITS, "--vmax", "1"),
         ("goal - start overflows for axis 0", "-1e+308 - 1e+308")),
        (("--start", "0", "1e308", "--goal", "1", "-1e308", *LIMITS, "--vmax", "1"),
         ("goal - start overflows for axis 1",)),
        (("--start", "0", "--goal", "1e300", *LIMITS, "--vmax", "1e-300"), ("profile of axis 0 is not finite", "inf")),
        (("--start", "0", "--goal", "1e308", "--jmax", "1e-300", "--amax", "1e-300", "--vmax", "1e-300", "--json"),
         ("profile of axis 0 is not finite", "nan")),
    ],
)  # fmt: skip
def test_plan_refuses_inputs_that_overflow_and_profiles_that_are_not_finite(plan, args, words):
    """1e308 - (-1e308) is inf: the plan was 'duration nan s' (JSON NaN) with exit 0."""
    proc = plan(*args)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("mobman: error: "), proc.stderr
    for word in words:
        assert word in lines[0], lines[0]
