"""Result files whose values are not a motion are refused when read, naming the column, row, time and value."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from tests.support.cli_run import run

QUIET_PAPER = "[time]\nduration = 1.0\ndt = 0.1\n[outputs]\nfigures = false\nanimation = false\n"


POSE = '[platform]\ntype = "polynomial"\nx = [0.0, 0.1]\n[joints.joint_1]\ntype = "poly5"\ngoal = [0.3]\n'


@pytest.fixture(scope="module")
def paper_result(tmp_path_factory) -> Path:
    """A result file of the paper's robot (11 rows, t = 0, 0.1, ..., 1 s) with its sidecar."""
    from mobman.cli import main

    base = tmp_path_factory.mktemp("result")
    (base / "s.toml").write_text(QUIET_PAPER + POSE)
    assert main(["torques", str(base / "s.toml"), "--out", str(base / "out")]) == 0
    return base / "out" / "result.csv"


def _edited(src: Path, dst: Path, column: str, row: int, value: str) -> Path:
    """A copy of ``src`` (and its sidecar) whose ``column`` holds the text ``value`` at data row ``row`` (from 1)."""
    lines = src.read_text().splitlines()
    k = lines[0].split(",").index(column)
    cells = lines[row].split(",")
    cells[k] = value
    lines[row] = ",".join(cells)
    dst.write_text("\n".join(lines) + "\n")
    shutil.copy(src.with_suffix(".json"), dst.with_suffix(".json"))
    return dst


@pytest.mark.parametrize(
    ("column", "row", "value", "says"),
    [
        ("x_F", 5, "1e308", "x_F is beyond 1e+09 m in magnitude at row 5 (t=0.4 s): 1e+308, not a motion"),
        ("phi", 3, "-2e9", "phi is beyond 1e+09 rad in magnitude at row 3 (t=0.2 s): -2000000000.0, not a motion"),
        ("theta_1", 11, "nan", "theta_1 is not finite at row 11 (t=1 s): nan, not a motion"),
        ("theta_1_dot", 2, "3e20", "theta_1_dot is beyond 1e+09 rad/s in magnitude at row 2 (t=0.1 s): 3e+20"),
        ("theta_l_dot", 4, "-inf", "theta_l_dot is not finite at row 4 (t=0.3 s): -inf, not a motion"),
        ("tau_1", 6, "inf", "tau_1 is not finite at row 6 (t=0.5 s): inf, not a motion"),
        ("t", 11, "1e300", "t is beyond 1e+09 s in magnitude at row 11: 1e+300, not a motion"),
    ],
)
@pytest.mark.parametrize("command", ["view", "simulate"])
def test_a_result_that_is_not_a_motion_is_refused_on_read(paper_result, tmp_path, capsys, command, column, row, value,
                                                          says):  # fmt: skip
    bad = _edited(paper_result, tmp_path / "bad.csv", column, row, value)
    out = tmp_path / ("v.html" if command == "view" else "sim")
    done = run(capsys, command, str(bad), "--out", str(out))
    assert done.returncode == 2  # was 0: viewed or replayed as it was
    (line,) = done.stderr.splitlines()
    assert line.startswith(f"mobman: error: {bad}: {says}"), line
    assert not out.exists()


def test_a_result_at_the_magnitude_bound_is_read(paper_result, tmp_path):
    from mobman.files.results import MAX_MAGNITUDE, read_result

    edge = _edited(paper_result, tmp_path / "edge.csv", "x_F", 5, repr(-MAX_MAGNITUDE))
    assert read_result(edge, allow_inconsistent=True).columns["x_F"][4] == -MAX_MAGNITUDE  # a number a file may hold
    zmp = _edited(paper_result, tmp_path / "zmp.csv", "zmp_x", 5, "nan")
    assert np.isnan(read_result(zmp).columns["zmp_x"][4])  # NaN is the ZMP's value at lift-off: not checked
