"""Command line: ``mobman paper`` (the paper's study), ``mobman plan`` (soft motion) and ``mobman view``.

The CLI is a thin shell over the library. Errors print one line on stderr
and exit with status 2; warnings print one line each and do not change the
status.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mobman.dynamics import torques
from mobman.errors import MobmanError, MobmanWarning, SlipError
from mobman.limits import check_limits, limits_table
from mobman.motion import time_grid
from mobman.report import paper_files, scenario_files
from mobman.results import csv_text, read_csv, write_files
from mobman.robot import load_robot, robot_info
from mobman.scenario import load_scenario
from mobman.simulation import SIMULATE_COLUMNS, SimulationOptions, replay, simulation_columns
from mobman.study import PLATFORMS, run_paper_study, summary_table
from mobman.trajectories import soft_motion
from mobman.viewer import VIEW_COLUMNS, view_result


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be positive and finite, got {text}")
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text}")
    return value


def _cmd_paper(args: argparse.Namespace) -> int:
    robot = load_robot()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MobmanWarning)
        study = run_paper_study(dt=args.dt, platform=args.platform, robot=robot)
    by_platform = {args.platform: study}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MobmanWarning)  # the comparison study's own slip is shown in its figure
        for other in PLATFORMS:
            if other != args.platform:
                by_platform[other] = run_paper_study(dt=args.dt, platform=other, robot=robot)
    by_platform = {name: by_platform[name] for name in PLATFORMS}
    out = Path(args.out)
    files = {out / name: content for name, content in paper_files(study, by_platform, robot).items()}
    write_files(files)
    n = len(next(iter(study.results.values())).motion.t)
    print(f"mobman paper: {args.platform} platform motion, dt={args.dt} s, {n} samples over 3.5 s")
    print(summary_table(study))
    for w in caught:
        if issubclass(w.category, MobmanWarning):
            print(f"warning: {w.message}", file=sys.stderr)
    print(f"wrote {len(files)} files to {out}/: open {out / 'index.html'}")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    robot = load_robot()
    columns = read_csv(Path(args.result), SIMULATE_COLUMNS)
    options = SimulationOptions(rtol=args.rtol, atol=args.rtol * 1e-2, saturate=args.saturate)
    sim = replay(robot, columns, options, str(args.result))
    out = Path(args.out)
    write_files({out / "simulated.csv": csv_text(simulation_columns(robot, sim, columns))})
    names = ("x_F", "y_F", "phi", "theta_1", "theta_2")
    worst = ", ".join(f"{n} {np.max(np.abs(sim.q[:, i] - columns[n])):.3g}" for i, n in enumerate(names))
    print(
        f"simulated {sim.t[-1] - sim.t[0]:g} s ({len(sim.t)} samples{', torques saturated' if args.saturate else ''})"
    )
    print(f"largest deviation from the planned motion [m, rad]: {worst}")
    print(f"largest wheel-slip residual {np.max(sim.residual):.3g} m/s")
    print(f"wrote {out / 'simulated.csv'}")
    return 0


def _cmd_torques(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    robot = scenario.robot
    result = torques(robot, scenario.motion())
    checks = check_limits(robot, result)
    residual, at = result.max_residual
    slips = residual > scenario.slip_tolerance
    if args.strict:
        bad = [c for c in checks if c.exceeded]
        if bad:
            c = bad[0]
            what = (f"torque {c.peak_torque:.4g} > {c.effort_limit:.4g} at t={c.torque_time:.2f} s"
                    if c.torque_margin < 0 else
                    f"speed {c.peak_speed:.4g} > {c.velocity_limit:.4g} at t={c.speed_time:.2f} s")  # fmt: skip
            raise MobmanError(f"{c.name} exceeds its URDF limit: {what} (--strict)")
        if slips:
            raise SlipError(
                f"the motion violates the no-slip constraint by {residual:.4g} m/s at t={at:.2f} s "
                f"(tolerance {scenario.slip_tolerance:g} m/s, --strict)"
            )
    table = limits_table(checks)
    out = Path(args.out)
    files = {
        out / name: content
        for name, content in scenario_files(robot, result, table + "\n", scenario.figures, scenario.animation).items()
    }
    write_files(files)
    print(f"mobman torques: {robot.name}, {len(result.motion.t)} samples over {result.motion.t[-1]:g} s")
    print(table)
    if slips:
        print(f"warning: the motion violates the no-slip constraint by {residual:.4g} m/s at t={at:.2f} s",
              file=sys.stderr)  # fmt: skip
    print(f"wrote {len(files)} files to {out}/: {', '.join(sorted(p.name for p in files))}")
    return 0


def _grid_points(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 3:
        raise argparse.ArgumentTypeError(f"the grid needs at least 3 points, got {text}")
    return value


def _cmd_retime(args: argparse.Namespace) -> int:
    from mobman.retime.report import retime_files, run_retime, summary_text  # matplotlib only when retiming

    run = run_retime(load_scenario(args.scenario), grid=args.grid, margin=args.margin, jerk_bounded=args.jerk_bounded)
    out = Path(args.out)
    files = {out / name: content for name, content in retime_files(run).items()}
    write_files(files)
    print(summary_text(run), end="")
    print(f"wrote {len(files)} files to {out}/: {', '.join(sorted(p.name for p in files))}")
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    robot = load_robot(None if args.robot == "paper" else args.robot)
    print(robot_info(robot))
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    robot = load_robot()
    columns = read_csv(Path(args.result), VIEW_COLUMNS)
    page = view_result(robot, columns, str(args.result))
    write_files({Path(args.out): page})
    print(f"wrote {args.out}")
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    traj = soft_motion(
        args.start, args.goal, jmax=args.jmax, amax=args.amax, vmax=args.vmax, v0=args.v0, a0=args.a0,
        vf=args.vf, af=args.af, duration=args.duration, synchronize=not args.independent,
    )  # fmt: skip
    if args.csv is not None:
        t = time_grid(traj.duration, args.dt) if traj.duration > 0 else np.zeros(1)
        if t[-1] < traj.duration:
            t = np.append(t, traj.duration)
        pos, vel, acc, jerk = traj.at(t)
        columns = {"t": t}
        for i in range(traj.n_axes):
            for suffix, values in (("", pos), ("_dot", vel), ("_ddot", acc), ("_dddot", jerk)):
                columns[f"axis_{i + 1}{suffix}"] = values[:, i]
        write_files({Path(args.csv): csv_text(columns)})
    if args.json:
        print(json.dumps({
            "duration": traj.duration,
            "durations": traj.durations.tolist(),
            "segment_durations": traj.segment_durations.tolist(),
            "segment_jerks": traj.segment_jerks.tolist(),
        }))  # fmt: skip
        return 0
    print(f"duration {traj.duration:.10g} s")
    print(f"{'axis':>4} {'duration [s]':>13}  segment durations [s] (jerk +-J, 0, ... as Eq. (15)-(17))")
    for i in range(traj.n_axes):
        segments = " ".join(f"{x:.6g}" for x in traj.segment_durations[i])
        print(f"{i + 1:>4} {traj.durations[i]:>13.10g}  {segments}")
    if args.csv is not None:
        print(f"wrote {args.csv}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mobman",
        description="Dynamics and jerk-bounded planning of non-holonomic mobile manipulators.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    paper = sub.add_parser("paper", help="reproduce the paper's study: wheel and hub torques of both trajectories")
    paper.add_argument("--out", default="paper-results", help="output directory (default: paper-results)")
    paper.add_argument("--dt", type=_positive_float, default=0.01, help="time step [s] (default: 0.01)")
    paper.add_argument(
        "--platform",
        choices=PLATFORMS,
        default="published",
        help="published: the paper's x=y=0.1t, phi=0.15t^2 (slips); feasible: heading from Eq. (1)",
    )
    paper.set_defaults(func=_cmd_paper)
    plan = sub.add_parser("plan", help="plan a jerk-bounded soft-motion profile; print its duration and segments")
    for name, help_text in (
        ("--start", "start position per axis"),
        ("--goal", "goal position per axis"),
        ("--jmax", "jerk bound per axis (one value for all) [unit/s^3]"),
        ("--amax", "acceleration bound [unit/s^2]"),
        ("--vmax", "velocity bound [unit/s]"),
    ):
        plan.add_argument(name, type=_finite_float, nargs="+", required=True, help=help_text)
    for name in ("--v0", "--a0", "--vf", "--af"):
        plan.add_argument(name, type=_finite_float, nargs="+", default=[0.0], help=f"boundary state {name[2:]}")
    plan.add_argument("--duration", type=_positive_float, help="arrive at this time [s] (not before the minimum)")
    plan.add_argument("--independent", action="store_true", help="each axis as fast as it can (no synchronisation)")
    plan.add_argument("--json", action="store_true", help="print JSON for machines")
    plan.add_argument("--csv", help="write samples (t, axis_i, axis_i_dot, _ddot, _dddot) to this file")
    plan.add_argument("--dt", type=_positive_float, default=0.01, help="sample step for --csv [s] (default 0.01)")
    plan.set_defaults(func=_cmd_plan)
    simulate_p = sub.add_parser("simulate", help="replay a result file's torques through the constrained dynamics")
    simulate_p.add_argument("result", help="a result CSV written by mobman (initial state, torque columns)")
    simulate_p.add_argument("--out", required=True, help="output directory (gets simulated.csv)")
    simulate_p.add_argument("--saturate", action="store_true", help="clip the torques at the URDF effort limits")
    simulate_p.add_argument("--rtol", type=_positive_float, default=1e-10, help="integrator tolerance (1e-10)")
    simulate_p.set_defaults(func=_cmd_simulate)
    torq = sub.add_parser("torques", help="wheel and joint torques of a scenario file (TOML)")
    torq.add_argument("scenario", help="the scenario file")
    torq.add_argument("--out", required=True, help="output directory (result.csv, summary.txt, figures, animation)")
    torq.add_argument("--strict", action="store_true", help="exceeded limits or slip are errors")
    torq.set_defaults(func=_cmd_torques)
    ret = sub.add_parser("retime", help="the fastest time law of a scenario's motion under the URDF limits")
    ret.add_argument("scenario", help="the scenario file; its motion is the path (s = its time)")
    ret.add_argument("--out", required=True, help="output directory (result.csv, summary.txt, figures, animation)")
    ret.add_argument("--jerk-bounded", action="store_true", help="scale the whole motion uniformly instead (q(k t))")
    ret.add_argument("--margin", type=_positive_float, default=1.0, help="factor on every effort and velocity limit")
    ret.add_argument("--grid", type=_grid_points, default=1000, help="grid points along the path (default 1000)")
    ret.set_defaults(func=_cmd_retime)
    info = sub.add_parser("info", help="what mobman finds in a robot: joints, wheels, masses, limits")
    info.add_argument("robot", help="'paper', a name of example-robot-data (tiago, tiago_no_hand) or a URDF path")
    info.set_defaults(func=_cmd_info)
    view = sub.add_parser("view", help="write a self-contained HTML animation of a result file")
    view.add_argument("result", help="a result CSV written by mobman (t, x_F, y_F, phi, theta_1, theta_2, ...)")
    view.add_argument("--out", required=True, help="the HTML file to write")
    view.set_defaults(func=_cmd_view)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except MobmanError as exc:
        print(f"mobman: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
