"""The Python examples in examples/ run as a user runs them (a fresh process each), and what they print holds."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HANG_GUARD = 600  # [s]: about ten times the slowest example on a loaded 2-core machine; not a speed check


def run_example(name: str, *args: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / name), *args], capture_output=True, text=True,
                          timeout=HANG_GUARD, env=env, cwd=ROOT)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    return proc.stdout


def test_every_python_example_is_tested():
    tested = set(re.findall(r'run_example\("(\w+\.py)"', Path(__file__).read_text()))
    assert {p.name for p in (ROOT / "examples").glob("*.py")} == tested


def test_load_a_urdf_finds_the_wheels_in_the_file():
    out = run_example("load_a_urdf.py")
    assert "driven wheels: left 'wheel_left_joint', right 'wheel_right_joint'; radius 0.2000 m" in out
    assert "actuators: wheel_left_joint, wheel_right_joint, joint_1, joint_2" in out


def test_torques_of_a_motion_rolls_without_slip():
    out = run_example("torques_of_a_motion.py")
    residual = float(re.search(r"residual \|A\(q\) q_dot\|: (\S+) m/s", out).group(1))
    assert residual < 1e-12  # a unicycle motion is feasible by construction
    assert re.search(r"^arm_1_joint\s+\d", out, re.M) and re.search(r"^wheel_left_joint\s+\d", out, re.M)


def test_retime_a_path_is_faster_than_the_uniform_scaling_and_the_scenario():
    out = run_example("retime_a_path.py")
    values = {k: float(v) for k, v in re.findall(r"^(scenario timing|time-optimal retiming|uniform scaling):\s+(\S+) s",
                                                  out, re.M)}  # fmt: skip
    assert values["time-optimal retiming"] <= values["uniform scaling"] < values["scenario timing"]
    assert re.search(r"t in \[0\.00, [\d.]+\] s: (effort|speed) of ", out)


def test_sweep_from_python_writes_a_table_whose_heavier_payload_needs_more_effort(tmp_path):
    folder = "payload-sweep"
    out = run_example("sweep_from_python.py", str(tmp_path / folder))
    rows = [line.split() for line in out.splitlines() if re.match(r"\s+\d+\.\d\s", line)]
    assert [float(r[0]) for r in rows] == [0.0, 2.0, 4.0]
    shoulder = [float(r[1]) for r in rows]
    assert shoulder[0] < shoulder[1] < shoulder[2]  # a heavier payload needs more shoulder torque
    assert (tmp_path / folder / "sweep.parquet").is_file()
