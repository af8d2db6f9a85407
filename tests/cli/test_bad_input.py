"""Every bad input is one stderr line and exit 2, with nothing written.

One table of CLI cases, each run in-process through ``mobman.cli.main``.
For every case: the exit status is the one expected (2, or 0 where the
input must work), stderr (file descriptor 2, so that C++ libraries' lines
are seen too) holds exactly one line, which names the problem and the
value, no "Traceback"; and the output is untouched: absent when there was
none, byte for byte the previous complete set when there was one. Each
case runs under an alarm, so that a hang fails instead of blocking.
"""

from __future__ import annotations

import errno
import json
import math
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from mobman.cli import main
from mobman.errors import DynamicsError, RobotError
from mobman.files import output
from mobman.files.results import read_csv
from tests.support.hang import hang_guard

CASE_SECONDS = 300
"""A hang guard, not a speed check [s]: about ten times the slowest case on a loaded 2-core machine."""
MAX_LINE = 400
"""Longest acceptable error line [characters] (a 1 MB value must not be echoed whole)."""

BASE = """[time]
duration = 1.0
dt = 0.1
[outputs]
figures = false
animation = false
"""
ANIMATED = BASE.replace("animation = false", "animation = true")
CSV_JOINT = BASE + '[joints.joint_1]\ntype = "csv"\nfile = "r.csv"\ncolumn = "x"\n'
POLY7 = BASE + '[joints.joint_1]\ntype = "poly7"\nstart = [0]\ngoal = [1]\n'
LONG = BASE.replace("duration = 1.0", "duration = 1000.0").replace("dt = 0.1", "dt = 10.0")
SOFT = '[joints.joint_1]\ntype = "soft_motion"\ngoal = 0.5\njmax = 1.0\namax = 1.0\nvmax = 1.0\n'
RESULT_HEADER = "t,x_F,y_F,phi,theta_1,theta_2,theta_l,theta_r"
SIMULATE_HEADER = (
    "t,x_F,y_F,phi,theta_1,theta_2,theta_l_dot,theta_r_dot,theta_1_dot,theta_2_dot,theta_1_ddot,theta_2_ddot,"
    "tau_l,tau_r,tau_1,tau_2"
)
SIMULATE_BACKWARDS = f"{SIMULATE_HEADER}\n1{',0' * 15}\n0{',0' * 15}\n"
SIDECAR_BAD_R = json.dumps(
    {"format": "mobman-result", "format_version": 1, "robot": {"kind": "paper", "params": {"r": -1}}}
)
PLAN = ["plan", "--start", "0", "--goal", "1", "--jmax", "1", "--amax", "1", "--vmax", "1"]
TWO_PARENTS = """<robot name="r">
<link name="base"/><link name="a"/><link name="c"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="c"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


LONG_NAME = "a" * 300
SWEEP_TEXT = (
    'scenario = "s.toml"\n[vary]\n"payload.mass" = [0.0, 1.0]\n'
)
PAYLOAD = BASE + "[payload]\nmass = 1.0\n"
PLAN_CSV = "t,axis_1,axis_1_dot,axis_1_ddot\n0,0,0,0\n0.1,0.005,0.1,1\n0.2,0.015,0.1,0\n"
"""A one-axis mobman plan --csv profile (its jerk column is not read)."""
MILLION = SWEEP_TEXT.replace('"payload.mass" = [0.0, 1.0]', '"payload.mass" = { start = 0.0, stop = 1.0, num = 1000 }\n'
                             '"time.dt" = { start = 0.05, stop = 0.1, num = 1000 }')  # fmt: skip


def sweep_file(text: str = SWEEP_TEXT) -> Callable[[Path], str]:
    """A sweep file over BASE (written as s.toml beside it)."""

    def write(d: Path) -> str:
        scenario(d, BASE)
        return scenario(d, text, "w.toml")

    return write


SWAPPED = "t,x_F,x_F_dot,y_F,phi,theta_1,theta_2,theta_l,theta_r\n" + "".join(
    f"{t / 10},0.1,{t / 100},0,0,0,0,0,0\n" for t in range(11)
)
"""x_F and x_F_dot swapped: x_F = 0.1 t would have x_F_dot = 0.1."""
SECOND_TAU_L = SIMULATE_HEADER + ",tau_l\n" + "".join(f"{i / 10}{',0' * 15},5\n" for i in range(6))
BIG_EFFORT = SIMULATE_HEADER + "\n" + "".join(f"{i / 10}{',0' * 11},{1e308 if i == 2 else 0},0,0,0\n" for i in range(6))


class Hung(Exception):
    """A case ran longer than CASE_SECONDS."""


@pytest.fixture(autouse=True)
def _alarm():
    with hang_guard(CASE_SECONDS, Hung):
        yield


def scenario(d: Path, text: str, name: str = "s.toml") -> str:
    (d / name).write_text(text, encoding="utf-8")
    return str(d / name)


def torques(text: str) -> Callable[[Path], list[str]]:
    return lambda d: ["torques", scenario(d, text), "--out", str(d / "out")]


def result_csv(d: Path, text: str | bytes, name: str = "r.csv") -> str:
    path = d / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    return str(path)


def view(text: str | bytes, out: str = "out") -> Callable[[Path], list[str]]:
    return lambda d: ["view", result_csv(d, text), "--robot", "paper", "--out", str(d / out) if out else ""]


def view_without_robot(d: Path) -> list[str]:
    """view r.csv, whose robot comes from its sidecar r.json."""
    return ["view", result_csv(d, f"{ROWS}1,0,0,0,0,0,0,0\n"), "--out", str(d / "out")]


def fifo(d: Path, name: str) -> str:
    os.mkfifo(d / name)
    return str(d / name)


def then(setup: Callable[[Path], object], argv: Callable[[Path], list[str]]) -> Callable[[Path], list[str]]:
    """argv after ``setup`` has prepared the case's folder."""

    def build(d: Path) -> list[str]:
        setup(d)
        return argv(d)

    return build


def file_at(name: str, data: str | bytes) -> Callable[[Path], object]:
    return lambda d: result_csv(d, data, name)


def run_folder(d: Path) -> None:
    """A folder ``run`` as torques writes it: result.csv inside."""
    (d / "run").mkdir()
    result_csv(d / "run", ROWS, "result.csv")


def foreign_dir(name: str) -> Callable[[Path], object]:
    """A folder holding a file that mobman did not write."""

    def make(d: Path) -> None:
        (d / name).mkdir()
        (d / name / "thesis.tex").write_text("mine")

    return make


def link_to_dir(d: Path) -> None:
    """out -> elsewhere/, a symbolic link to a folder."""
    (d / "elsewhere").mkdir()
    (d / "out").symlink_to(d / "elsewhere")


@dataclass(frozen=True)
class Case:
    """argv: builds its inputs in the case's folder and returns the arguments; expect: in the stderr line."""

    name: str
    argv: Callable[[Path], list[str]]
    expect: tuple[str, ...]
    code: int = 2
    previous: bool = False  # run with a complete earlier set in out/ (it must stay intact)
    output: str = "out"  # the output path, relative to the case's folder ('' when there is none)


ROWS = f"{RESULT_HEADER}\n0,0,0,0,0,0,0,0\n"
CASES = [
    # 3. never NaN with exit 0
    Case("phi_1e200", torques(BASE + '[platform]\ntype = "polynomial"\nphi = [0.0, 1e200]\n'),
         ("platform.phi[1] is 1e+200", "1e+09"), previous=True),
    Case("retime_jerk_scale_without_jerk_bounded",
         lambda d: ["retime", scenario(d, BASE + SOFT), "--out", str(d / "out"), "--jerk-scale", "2"],
         ("--jerk-scale 2 sets the jerk limits of --jerk-bounded",)),
    Case("retime_no_ground_with_a_tip_margin",
         lambda d: ["retime", scenario(d, BASE + SOFT), "--out", str(d / "out"), "--no-ground", "--tip-margin", "0.1"],
         ("--tip-margin is a ground condition",)),
    Case("ground_contacts_on_the_paper_robot", torques(BASE + '[ground]\ncontacts = ["caster_front"]\n'),
         ("contacts does not apply to the paper's robot",)),
    Case("phi_nan", torques(BASE + '[platform]\ntype = "polynomial"\nphi = [0.0, nan]\n'),
         ("platform.phi[1] must be finite", "nan")),
    Case("jmax_1e-300_is_slow_not_broken", torques(BASE + SOFT.replace("jmax = 1.0", "jmax = 1e-300")),
         ("joints.joint_1", "cut off"), code=0),
    Case("goal_1e308", torques(BASE + SOFT.replace("goal = 0.5", "goal = 1e308")),
         ("joints.joint_1.goal is 1e+308",), previous=True),
    Case("poly7_span_1e-300", torques(POLY7 + "tf = 1e-300\n"),
         ("joints.joint_1", "tf - t0 = 1e-300 s is shorter than 1e-09 s")),
    # 4. hangs
    Case("path_1e300", torques(BASE + '[platform]\ntype = "path"\nx = [0.0, 1e300]\n'), ("platform.x[1] is 1e+300",)),
    Case("scenario_fifo", lambda d: ["torques", fifo(d, "s.toml"), "--out", str(d / "out")], ("not a regular file",)),
    Case("scenario_dev_zero", lambda d: ["torques", "/dev/zero", "--out", str(d / "out")],
         ("/dev/zero", "not a regular file")),
    Case("robot_fifo", lambda d: ["info", fifo(d, "r.urdf")], ("r.urdf", "not a regular file"), output=""),
    # 5. unbounded memory: refused before anything is allocated
    Case("duration_1e9", torques(BASE.replace("duration = 1.0", "duration = 1e9")),
         ("1e+10 time samples", "--max-samples"), previous=True),
    Case("duration_just_beyond_1e9", torques(BASE.replace("duration = 1.0", "duration = 1000000001.0")),
         ("time.duration is 1000000001.0", "beyond 1e+09")),
    Case("dt_1e-9", torques(BASE.replace("dt = 0.1", "dt = 1e-9")), ("1e+09 time samples", "--max-samples")),
    Case("duration_over_max_samples", lambda d: [*torques(BASE)(d), "--max-samples", "10"],
         ("11 time samples", "limit of 10")),
    Case("animation_frames", torques(LONG.replace("animation = false", "animation = true")),
         ("3e+04 animation frames", "--max-samples")),
    Case("animation_frames_under_max_samples", lambda d: [*torques(ANIMATED)(d), "--max-samples", "20"],
         ("30 animation frames", "limit of 20")),
    Case("animation_frames_raised_by_max_samples", lambda d: [*torques(ANIMATED)(d), "--max-samples", "40"], (),
         code=0),
    Case("plan_goal_1e8_csv", lambda d: [*PLAN[:4], "1e8", *PLAN[5:], "--csv", str(d / "out")],
         ("1e+10 time samples", "--max-samples")),
    Case("plan_goal_1e12_csv", lambda d: [*PLAN[:4], "1e12", *PLAN[5:], "--csv", str(d / "out")],
         ("the profile lasts 1e+12 s",)),
    Case("view_span_1e9", view(f"{ROWS}1e9,0,0,0,0,0,0,0\n"), ("3e+10 animation frames", "--max-samples")),
    # 6. tracebacks instead of one line
    Case("view_binary_csv", view(b"t,x_F\n\xff\xfe\x00\x01\n"), ("r.csv is not a text CSV file",)),
    Case("simulate_binary_csv", lambda d: ["simulate", result_csv(d, b"t,x\n\xff\xfe\x00\n"), "--out", str(d / "out"),
                                           "--robot", "paper"],
         ("r.csv is not a text CSV file",), previous=True),
    Case("csv_joint_binary", then(file_at("r.csv", b"t,x\n\xff\xfe\n"), torques(CSV_JOINT)),
         ("r.csv is not a text CSV file",)),
    Case("csv_joint_nul_path", torques(BASE + '[joints.joint_1]\ntype = "csv"\nfile = "a\\u0000b.csv"\n'),
         ("a\\x00b.csv", "NUL byte")),
    Case("scenario_nul_path", lambda d: ["torques", str(d / "a\0b.toml"), "--out", str(d / "out")], ("NUL byte",)),
    Case("out_nul_path", lambda d: ["torques", scenario(d, BASE), "--out", f"{d}/a\0b"], ("--out", "NUL byte"),
         output=""),
    Case("robot_nul_path", lambda d: ["info", "a\0b.urdf"], ("NUL byte",), output=""),
    Case("duration_1_and_400_zeros", torques(BASE.replace("duration = 1.0", "duration = 1" + "0" * 400)),
         ("time.duration", "401 digits")),
    Case("nested_5000_deep", torques(BASE + "[platform]\nx = " + "[" * 5000 + "]" * 5000 + "\n"),
         ("nested too deeply",)),
    Case("hold_1e308", torques(BASE.replace("figures = false", "figures = true") +
                               '[joints.joint_1]\ntype = "hold"\nvalue = 1e308\n'),
         ("joints.joint_1.value is 1e+308",), previous=True),
    Case("simulate_a_run_folder", then(run_folder, lambda d: ["simulate", str(d / "run"), "--out", str(d / "out")]),
         ("run: it is a directory (a run's folder: give its", "run/result.csv)"), previous=True),
    Case("view_out_existing_dir", then(foreign_dir("out"), view(f"{ROWS}1,0,0,0,0,0,0,0\n")),
         ("out", "is a directory")),
    Case("plan_csv_existing_dir", then(foreign_dir("out"), lambda d: [*PLAN, "--csv", str(d / "out")]),
         ("out", "is a directory")),
    Case("torques_out_empty", lambda d: ["torques", scenario(d, BASE), "--out", ""], ("--out", "must be a path"),
         output=""),
    Case("plan_csv_empty", lambda d: [*PLAN, "--csv", ""], ("--csv", "must be a path"), output=""),
    Case("view_out_empty", view(f"{ROWS}1,0,0,0,0,0,0,0\n", out=""), ("--out", "must be a path"), output=""),
    Case("simulate_out_blank", lambda d: ["simulate", result_csv(d, ROWS), "--out", " "], ("--out", "must be a path"),
         output=""),
    Case("sidecar_nested_deep", then(file_at("r.json", "[" * 100_000 + "]" * 100_000),
                                     view_without_robot),
         ("r.json", "nested too deeply")),
    Case("sidecar_bad_parameter", then(file_at("r.json", SIDECAR_BAD_R),
                                       view_without_robot),
         ("r.json", "PaperParameters.r must be finite and positive, got -1")),
    Case("out_is_a_symlink", then(link_to_dir, torques(BASE)), ("out", "symbolic link")),
    Case("plan_profile_shorter_than_dt_csv", lambda d: [*PLAN[:4], "1e-8", *PLAN[5:], "--csv", str(d / "out")], (),
         code=0),
    # 7. wrong acceptance
    Case("urdf_two_parents_info", lambda d: ["info", scenario(d, TWO_PARENTS, "two.urdf")],
         ("link 'c' has two parent joints", "'j1' and 'j2'"), output=""),
    Case("urdf_two_parents_torques", then(file_at("two.urdf", TWO_PARENTS), torques('robot = "two.urdf"\n' + BASE)),
         ("two parent joints",)),
    Case("view_time_backwards", view(f"{RESULT_HEADER}\n1,0,0,0,0,0,0,0\n0,0,0,0,0,0,0,0\n"),
         ("r.csv", "t[1]=0.0 s follows t[0]=1.0 s")),
    # 8. messages that are one clear line
    Case("urdf_malformed_xml", lambda d: ["info", scenario(d, '<robot name="r"><link name="a">', "bad.urdf")],
         ("bad.urdf does not parse as URDF",), output=""),
    Case("view_header_only", view(f"{RESULT_HEADER}\n"), ("r.csv has a header but no rows",)),
    Case("csv_joint_header_only", then(file_at("r.csv", "t,x\n"), torques(CSV_JOINT)),
         ("r.csv has a header but no rows",), previous=True),
    Case("view_utf8_bom", view(b"\xef\xbb\xbf" + f"{ROWS}1,0.1,0,0,0,0,0,0\n".encode()), (), code=0),
    Case("csv_joint_utf8_bom", then(file_at("r.csv", "\ufefft,x\n" + "".join(f"{i / 5},{i / 50}\n" for i in range(6))),
                                    torques(CSV_JOINT)), (), code=0),
    Case("out_under_a_file", then(file_at("afile", "x"), lambda d: [*torques(BASE)(d)[:-1], str(d / "afile" / "out")]),
         ("afile is a file, not a directory",), output="afile"),
    Case("out_is_a_file", then(file_at("out", "x"), torques(BASE)), ("a file of that name exists",)),
    Case("out_holds_other_files", then(foreign_dir("out"), torques(BASE)), ("files that mobman did not write",)),
    Case("simulate_time_backwards_names_file", lambda d: ["simulate", result_csv(d, SIMULATE_BACKWARDS), "--out",
         str(d / "out"), "--robot", "paper"], ("r.csv", "t[1]=0.0 s follows t[0]=1.0 s"), previous=True),
    Case("simulate_without_sidecar_asks_for_the_robot", lambda d: ["simulate", result_csv(d, ROWS), "--out",
         str(d / "out")], ("r.csv has no sidecar r.json naming its robot; give the robot with --robot",)),
    Case("simulate_misses_columns", lambda d: ["simulate", result_csv(d, ROWS), "--out", str(d / "out"), "--robot",
                                               "paper"],
         ("r.csv lacks the column(s) theta_l_dot",)),
    Case("scenario_v0_names_key", torques(BASE + SOFT + "v0 = 5.0\n"), ("joints.joint_1", "v0=5", "vmax=1")),
    Case("scenario_tf_names_key", torques(POLY7 + "t0 = 1.0\ntf = 0.5\n"), ("joints.joint_1", "tf must be after t0")),
    Case("value_of_1mb", torques(BASE + '[joints.joint_1]\ntype = "hold"\nvalue = "' + "x" * 10**6 + '"\n'),
         ("joints.joint_1.value", "(1000002 characters)")),
    Case("key_of_1mb", torques(BASE + "x" * 10**6 + " = 1\n"), ("unknown key", "(1000002 characters)")),
    Case("robot_of_1mb", torques(f'robot = "{"x" * 10**6}"\n' + BASE), ("cannot read robot", "characters")),
    Case("plan_goal_-1e3", lambda d: [*PLAN[:4], "-1e3", *PLAN[5:]], (), code=0, output=""),
    Case("plan_independent_with_duration", lambda d: [*PLAN, "--independent", "--duration", "10"],
         ("--independent", "--duration"), output=""),
    Case("plan_two_starts_one_goal", lambda d: ["plan", "--start", "0", "0", *PLAN[3:]],
         ("--start gives 2 axes and --goal 1",), output=""),
    Case("plan_negative_jmax", lambda d: [*PLAN[:6], "-1", *PLAN[7:]], ("jmax must be positive", "-1"), output=""),
    Case("paper_dt_nan", lambda d: ["paper", "--dt", "nan", "--out", str(d / "out")], ("--dt", "nan")),
    Case("torques_missing_argument", lambda d: ["torques", "--out", str(d / "out")], ("required", "scenario")),
    # Issue 24 (the attack on the new surface). 7. names longer than the file system allows
    Case("out_name_300_bytes", lambda d: [*torques(BASE)(d)[:-1], str(d / LONG_NAME)],
         ("--out", "has a name of 300 bytes", "allows 215"), output=""),
    Case("sweep_out_name_240_bytes", lambda d: ["sweep", sweep_file()(d), "--out",
                                                str(d / LONG_NAME[:240])], ("--out", "240 bytes"), output=""),
    Case("view_input_name_300_bytes", lambda d: ["view", str(d / f"{LONG_NAME}.csv"), "--out", str(d / "out")],
         ("argument result", "304 bytes"), output="out"),
    Case("plan_csv_name_300_bytes", lambda d: [*PLAN, "--csv", str(d / LONG_NAME)], ("--csv", "300 bytes"),
         output=""),
    Case("path_of_5000_bytes", lambda d: [*torques(BASE)(d)[:-1], str(d / "/".join(["abc"] * 1300))],
         ("--out", "the system allows"), output=""),
    # 8. numbers: one conversion, naming the key
    Case("ground_mu_1_and_400_zeros", torques(BASE + "[ground]\nmu = 1" + "0" * 400 + "\n"),
         ("ground.mu", "401 digits")),
    Case("ground_mu_inf", torques(BASE + "[ground]\nmu = inf\n"), ("ground.mu must be a positive friction", "inf")),
    Case("ground_mu_5e-324_is_not_a_lift_off", torques(BASE + "[ground]\nmu = 5e-324\n"),
         ("ground.mu is 4.94066e-324, below 1e-06",)),
    Case("payload_mass_of_400_digits", torques(BASE + "[payload]\nmass = 1" + "0" * 400 + "\n"),
         ("payload.mass", "401 digits")),
    Case("payload_inertia_rounding_is_accepted", torques(PAYLOAD + "inertia = [-1e-13, 1e-3, 1e-3]\n"),
         (), code=0),
    Case("payload_inertia_negative_is_refused", torques(PAYLOAD + "inertia = [-1e-3, 1e-3, 1e-3]\n"),
         ("payload inertia must be positive semi-definite",)),
    Case("sweep_value_of_400_digits", lambda d: ["sweep", sweep_file(SWEEP_TEXT.replace("[0.0, 1.0]", "[1" + "0" * 400
                                                 + "]"))(d), "--out", str(d / "out")],
         ("payload.mass", "401 digits")),
    Case("sweep_range_stop_inf", lambda d: ["sweep", sweep_file(SWEEP_TEXT.replace(
        "[0.0, 1.0]", "{ start = 0.0, stop = inf, num = 3 }"))(d), "--out", str(d / "out")],
         ("stop must be finite", "inf")),
    # 5. result files checked for what they claim
    Case("view_duplicate_column", view(f"{RESULT_HEADER},tau_l,tau_l\n0{',0' * 9}\n"),
         ("r.csv", "names the column(s) tau_l more than once")),
    Case("view_positions_and_rates_swapped", view(SWAPPED), ("r.csv", "x_F is not the integral of x_F_dot")),
    # export has no --allow-inconsistent: what it writes goes to a robot's controllers
    Case("export_positions_and_rates_swapped", lambda d: ["export", result_csv(d, SWAPPED), "--robot", "paper",
                                                          "--out", str(d / "bag")],
         ("r.csv", "x_F is not the integral of x_F_dot")),
    Case("export_allow_inconsistent", lambda d: ["export", result_csv(d, SWAPPED), "--robot", "paper",
                                                 "--out", str(d / "bag"), "--allow-inconsistent"],
         ("unrecognized arguments: --allow-inconsistent",)),
    Case("simulate_second_tau_l_column", lambda d: ["simulate", result_csv(d, SECOND_TAU_L), "--robot", "paper",
                                                    "--out", str(d / "out")],
         ("r.csv", "names the column(s) tau_l more than once")),
    Case("view_inconsistent_file_when_asked", lambda d: [*view(SWAPPED)(d), "--allow-inconsistent"], (), code=0),
    Case("simulate_effort_of_1e308", lambda d: ["simulate", result_csv(d, BIG_EFFORT), "--robot", "paper",
                                                "--out", str(d / "out")],
         ("tau_l is 1e+308", "too large to interpolate")),
    # 11. budgets in bytes
    Case("torques_past_the_memory_budget", torques(BASE.replace("dt = 0.1", "dt = 1e-6")),
         ("bytes of memory", "1000001 samples", "--max-memory"), previous=True),
    Case("torques_max_memory_1k", lambda d: [*torques(BASE)(d), "--max-memory", "1K"],
         ("bytes of memory", "limit of 1024")),
    Case("max_memory_not_a_size", lambda d: [*torques(BASE)(d), "--max-memory", "2X"], ("--max-memory", "not a size")),
    Case("plan_csv_past_the_memory_budget", lambda d: [*PLAN, "--csv", str(d / "out"), "--max-memory", "10K"],
         ("bytes of memory", "for --csv", "--max-memory")),
    Case("paper_past_the_memory_budget", lambda d: ["paper", "--dt", "1e-6", "--out", str(d / "out")],
         ("bytes of memory", "--max-memory")),
    # Issue 24, the leftovers. 1. export --joints names checked against --robot
    Case("export_joints_misspelt", lambda d: ["export", result_csv(d, PLAN_CSV), "--joints", "joint_l", "--robot",
                                              "paper", "--out", str(d / "out"), "--format", "yaml"],
         ("--joints", "no arm joint 'joint_l'", "did you mean")),
    Case("export_joints_a_wheel", lambda d: ["export", result_csv(d, PLAN_CSV), "--joints", "wheel_left_joint",
                                             "--robot", "paper", "--out", str(d / "out")],
         ("--joints", "'wheel_left_joint'", "driven wheel")),
    Case("export_joints_of_the_robot", lambda d: ["export", result_csv(d, PLAN_CSV), "--joints", "joint_1", "--robot",
                                                  "paper", "--out", str(d / "out"), "--format", "yaml"], (), code=0),
    # 8. the attack's rerun: a plan profile exported as it could not be played
    Case("export_plan_nan", lambda d: ["export", result_csv(d, PLAN_CSV.replace("0.1,0.005", "0.1,nan")), "--joints",
                                       "joint_1", "--out", str(d / "out")], ("axis_1 is nan at row 2",)),
    Case("export_plan_time_backwards", lambda d: ["export", result_csv(d, PLAN_CSV.replace("0.2,", "0.05,")),
                                                  "--joints", "joint_1", "--out", str(d / "out")],
         ("t = 0.05 s at row 3 does not follow t = 0.1 s", "times must increase")),
    Case("export_plan_time_1e300", lambda d: ["export", result_csv(d, PLAN_CSV.replace("0.2,", "1e300,")),
                                              "--joints", "joint_1", "--out", str(d / "out")],
         ("t = 1e+300 s at row 3", "int32 seconds")),
    Case("export_plan_of_one_row", lambda d: ["export", result_csv(d, "t,axis_1,axis_1_dot,axis_1_ddot\n0,0,0,0\n"),
                                              "--joints", "joint_1", "--out", str(d / "out"), "--format", "yaml"],
         ("1 sample(s); a trajectory needs at least 2",)),  # its own reader refuses such a file
    Case("export_result_time_3e9", lambda d: ["export", result_csv(d, PLAN_CSV.replace("0.2,", "3e9,")),
                                              "--joints", "joint_1", "--out", str(d / "out"), "--format", "yaml"],
         ("t = 3e+09 s at row 3",)),
    Case("trajectory_topic_of_a_yaml_file", then(file_at("t.yaml", "joint_names: [joint_1]\npoints: []\n"), torques(
        'robot = "paper"\n[trajectory]\nfile = "t.yaml"\ntopic = "/x"\n')), ("trajectory.topic = '/x'", "YAML file")),
    Case("twist_topic_of_a_yaml_file", then(file_at("v.yaml", "header: {}\n"), torques(
        BASE + '[platform]\ntype = "twist"\nfile = "v.yaml"\ntopic = "/x"\n')), ("platform.topic = '/x'", "YAML")),
    # 2. a smoothing option of the other method
    Case("bag_window_with_the_spline", lambda d: ["torques", "--bag", str(d / "bag"), "--robot", "paper", "--window",
                                                  "0.2", "--out", str(d / "out")],
         ("--window 0.2 is the Savitzky-Golay window", "--smoothing savgol")),
    Case("bag_lam_with_savgol", lambda d: ["torques", "--bag", str(d / "bag"), "--robot", "paper", "--smoothing",
                                           "savgol", "--lam", "3", "--out", str(d / "out")],
         ("--lam 3 is the smoothing spline's penalty", "--window")),
    Case("source_window_with_the_spline", torques('robot = "paper"\n[source]\nbag = "bag"\nwindow = 0.2\n'),
         ("source.window 0.2", 'source.smoothing = "savgol"')),
    # 5. plan: no profile beyond sense
    Case("plan_jmax_1e-300", lambda d: [*PLAN[:6], "1e-300", *PLAN[7:]],
         ("the profile lasts 3.17e+100 s", "more than 1e+09 s", "--jmax"), output=""),
    Case("plan_duration_1e300", lambda d: [*PLAN, "--duration", "1e300"], ("--duration 1e+300 s", "1e+09"),
         output=""),
    Case("plan_a_year_is_planned", lambda d: [*PLAN[:6], "1e-20", *PLAN[7:]], (), code=0, output=""),
    # 6. memory estimates: retime's grid, a CSV joint's spline and table, a sweep's table
    Case("retime_grid_past_the_memory_budget",
         lambda d: ["retime", scenario(d, BASE + SOFT), "--out", str(d / "out"), "--grid", "100000"],
         ("a retiming grid of 100000 points (--grid)", "--max-memory")),
    Case("csv_joint_spline_past_the_memory_budget",
         then(file_at("r.csv", "t,x\n" + "".join(f"{i / 1000},{i / 1e4}\n" for i in range(1001))),
              lambda d: [*torques(CSV_JOINT)(d), "--max-memory", "60K"]),
         ("a spline through 1001 samples of r.csv", "--max-memory")),
    Case("csv_joint_table_past_the_memory_budget",
         then(file_at("r.csv", "t,x\n" + "".join(f"{i / 20000},{i / 2e5}\n" for i in range(20001))),
              lambda d: [*torques(CSV_JOINT)(d), "--max-memory", "300K"]),
         ("20002 rows of 2 columns", "r.csv", "--max-memory")),
    # 7. a sweep of 10^6 cases: counted and refused without building them
    Case("sweep_of_a_million_cases_past_the_memory_budget", lambda d: ["sweep", sweep_file(MILLION)(d), "--out",
                                                                       str(d / "out"), "--workers", "1"],
         ("a table of 1000000 cases", "--max-memory")),
    Case("sweep_of_a_million_cases_keep_beyond", lambda d: ["sweep", sweep_file(MILLION)(d), "--out", str(d / "out"),
                                                            "--keep", "1000000"],
         ("--keep 1000000", "cases 0 to 999999")),
]  # fmt: skip


def _snapshot(root: Path) -> dict[str, bytes | None]:
    """Every file (bytes) and folder (None) under ``root``, by relative path; {} when it does not exist."""
    if root.is_file():
        return {".": root.read_bytes()}
    if not root.is_dir():
        return {}
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None) for p in sorted(root.rglob("*"))}


@pytest.fixture(scope="module")
def previous_set(tmp_path_factory) -> Path:
    """A complete output set of a good scenario (figures, animation and index included)."""
    d = tmp_path_factory.mktemp("previous")
    text = BASE.replace("figures = false", "figures = true").replace("animation = false", "animation = true")
    assert main(["torques", scenario(d, text + SOFT), "--out", str(d / "out")]) == 0
    return d / "out"


def _staging_left(d: Path) -> list[str]:
    return [p.name for p in d.rglob(".*") if output._STAGING in p.name or p.name.startswith(".out.")]


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_cli_case(case: Case, tmp_path: Path, capfd, previous_set: Path) -> None:
    if case.previous:
        shutil.copytree(previous_set, tmp_path / "out")
    argv = case.argv(tmp_path)
    target = tmp_path / case.output if case.output else None
    before = _snapshot(target) if target is not None else {}
    capfd.readouterr()
    try:
        code: object = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    out, err = capfd.readouterr()
    lines = err.splitlines()
    assert "Traceback" not in err and "RuntimeWarning" not in err, err[:2000]
    assert code == case.code, err[:2000]
    if case.code == 2:
        assert len(lines) == 1, err[:2000]
        line = lines[0]
        assert line.startswith("mobman") and ": error: " in line, line
        assert len(line) <= MAX_LINE, line[:MAX_LINE]
        for part in case.expect:
            assert part in line, line
        if target is not None:
            assert _snapshot(target) == before, f"{target} changed"
    else:
        assert len(lines) <= 1, err[:2000]
        for part in case.expect:
            assert part in err, err
    assert not _staging_left(tmp_path), _staging_left(tmp_path)
    if case.code == 0 and target is not None and (target / "result.csv").is_file():
        cols = read_csv(target / "result.csv")
        assert all(np.all(np.isfinite(v)) for v in cols.values())
        assert (target / output.MARKER).is_file()


def test_plan_reads_minus_1e3_as_minus_1000(capsys) -> None:
    assert main([*PLAN[:4], "-1e3", *PLAN[5:]]) == 0
    exponent = capsys.readouterr().out
    assert main([*PLAN[:4], "-1000", *PLAN[5:]]) == 0
    assert capsys.readouterr().out == exponent
    assert "duration 1002 s" in exponent  # 1000 rad at V_max = 1 rad/s, plus A/J + V/A = 2 s of ramps


def test_a_profile_shorter_than_the_step_is_sampled_at_its_ends(tmp_path: Path) -> None:
    """plan --csv of a 1e-8 rad move (6.84 ms, shorter than dt = 10 ms): its two ends, exactly."""
    assert main([*PLAN[:4], "1e-8", *PLAN[5:], "--csv", str(tmp_path / "p.csv")]) == 0
    cols = read_csv(tmp_path / "p.csv")
    duration = 4 * (1e-8 / (2 * 1.0)) ** (1 / 3)  # below every limit: four jerk segments of T, d = 2 J T^3
    np.testing.assert_allclose(cols["t"], [0.0, duration], rtol=1e-12)
    np.testing.assert_allclose(cols["axis_1"], [0.0, 1e-8], rtol=1e-12, atol=1e-22)


def test_bom_result_is_read_like_the_plain_one(tmp_path: Path) -> None:
    text = f"{ROWS}1,0.1,0,0,0,0,0,0\n".encode()
    plain = read_csv(Path(result_csv(tmp_path, text, "plain.csv")))
    bom = read_csv(Path(result_csv(tmp_path, b"\xef\xbb\xbf" + text, "bom.csv")))
    assert list(bom) == list(plain) == RESULT_HEADER.split(",")
    for name in plain:
        np.testing.assert_array_equal(bom[name], plain[name])


def _disk_full_after(monkeypatch, n_ok: int) -> list[int]:
    """Make mobman.files.output._write_bytes fail with ENOSPC after ``n_ok`` files (a disk that fills up midway)."""
    real = output._write_bytes
    calls = [0]

    def write(path, content, mode):
        calls[0] += 1
        if calls[0] > n_ok:
            with open(path, "wb") as fh:  # half a file, as a full disk leaves it
                fh.write((content.encode() if isinstance(content, str) else content)[:10])
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(path, content, mode)

    monkeypatch.setattr(output, "_write_bytes", write)
    return calls


@pytest.mark.parametrize("n_ok", [0, 3])
def test_full_disk_while_writing_a_set_keeps_the_old_one(tmp_path, monkeypatch, capfd, previous_set, n_ok) -> None:
    out = tmp_path / "out"
    shutil.copytree(previous_set, out)
    before = _snapshot(out)
    calls = _disk_full_after(monkeypatch, n_ok)
    text = BASE.replace("figures = false", "figures = true") + SOFT.replace("goal = 0.5", "goal = 0.3")
    capfd.readouterr()
    assert main(["torques", scenario(tmp_path, text), "--out", str(out)]) == 2
    err = capfd.readouterr().err
    assert calls[0] == n_ok + 1
    assert err.count("\n") == 1 and "No space left on device" in err and str(out) in err, err
    assert _snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "s.toml"]


def test_full_disk_for_a_new_set_leaves_nothing(tmp_path, monkeypatch, capfd) -> None:
    _disk_full_after(monkeypatch, 2)
    assert main(["torques", scenario(tmp_path, BASE), "--out", str(tmp_path / "new")]) == 2
    assert "No space left on device" in capfd.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_full_disk_for_one_file_keeps_the_old_one(tmp_path, monkeypatch, capfd) -> None:
    csv = tmp_path / "plan.csv"
    csv.write_text("old\n")

    def full(self, data):
        with open(self, "wb") as fh:
            fh.write(data[:10])
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Path, "write_bytes", full)
    monkeypatch.setattr(output, "_write_pieces", lambda path, pieces: full(path, "".join(pieces).encode()))
    assert main([*PLAN, "--csv", str(csv)]) == 2
    monkeypatch.undo()
    err = capfd.readouterr().err
    assert err.count("\n") == 1 and "No space left on device" in err and "plan.csv" in err, err
    assert csv.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.csv"]


def test_a_staging_left_by_a_killed_run_is_removed(tmp_path, capfd) -> None:
    """SIGKILL cannot be caught: the next run writing to the same place removes that run's staging."""
    dead = os.fork()
    if dead == 0:
        os._exit(0)
    os.waitpid(dead, 0)  # a process id that no longer exists
    stale = tmp_path / f".out{output._STAGING}{dead}-abc"
    stale.mkdir()
    (stale / "result.csv").write_text("half")
    alive = tmp_path / f".out{output._STAGING}{os.getppid()}-xyz"  # a live process's staging is left alone
    alive.mkdir()
    assert main(["torques", scenario(tmp_path, BASE), "--out", str(tmp_path / "out")]) == 0
    assert not stale.exists() and alive.is_dir()
    assert (tmp_path / "out" / "result.csv").is_file()


def test_paper_parameters_refuse_negative_and_nan() -> None:
    from mobman.robot.paper_parameters import PaperParameters

    with pytest.raises(RobotError, match=r"PaperParameters\.r must be finite and positive, got -1"):
        PaperParameters(r=-1)
    with pytest.raises(RobotError, match=r"PaperParameters\.m_1 .* got nan"):
        PaperParameters(m_1=math.nan)


def test_torques_refuse_time_running_backwards(robot) -> None:
    from mobman.dynamics.inverse import torques as library_torques
    from mobman.motion import Motion

    z = np.zeros((3, 5))
    for t, message in (
        ([0.0, 0.2, 0.1], r"t\[2\]=0.1 s follows t\[1\]=0.2 s"),
        ([0.0, 0.1, 0.1], r"t\[2\]=0.1 s follows t\[1\]=0.1 s"),
        ([0.0, math.nan, 0.2], r"t\[1\]=nan s is not finite"),
    ):
        with pytest.raises(DynamicsError, match=message):
            library_torques(robot, Motion(np.array(t), z, z, z, np.zeros((3, 2))))
    with pytest.raises(DynamicsError, match="2 times for"):
        library_torques(robot, Motion(np.array([0.0, 1.0]), z, z, z, np.zeros((3, 2))))
