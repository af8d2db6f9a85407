"""Command line: ``mobman paper | torques | view | simulate | plan | retime | export | compile | info | sweep``.

The CLI is a thin shell over the library. Each command imports what it
needs when it runs, so ``mobman --help`` and ``mobman plan`` start quickly.
Errors print one line on stderr and exit with status 2; warnings print one
line each and do not change the status. Ctrl-C, SIGTERM and SIGHUP end a
run with one line and status 130, 143 or 129; an interrupted run leaves its
previous output as it was (outputs are swapped into place whole).
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
import re
import signal
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

CSV_COPIES = 3
"""Arrays of each --csv column held at once: the profile's samples, the column and the block being formatted."""
MAX_PLAN_DURATION = 1e9
"""Longest profile ``mobman plan`` gives [s] (32 years): beyond it a limit is in the wrong unit, not a motion."""
MAX_SAMPLES_HELP = "largest number of time samples (or animation frames) a run may compute (default 10^7)"


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised where the program is so that clean-up runs."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _first_line(exc: BaseException) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


_late: list[int] | None = None
"""Signals that came once the command's work was done (None while it works): reported by :func:`main`."""


_raised: list[int] = []
"""Signals raised into the run (:func:`_raise_terminated`, :func:`_interrupt`): whatever exception then ends the
run is their doing, even where an extension module's import turned it into another (NumPy's: 'PyCapsule_Import
could not import module "datetime"', an ImportError, for a SIGHUP that landed in its C initialisation)."""


def _raise_terminated(signum: int, frame: object) -> None:
    if _late is not None:  # the run is complete: say so and end with 128 + signal, outputs whole
        _late.append(signum)
        return
    _raised.append(signum)
    raise Terminated(signum)


def _interrupt(signum: int, frame: Any) -> None:
    """Python's own Ctrl-C handler (KeyboardInterrupt), the signal noted in :data:`_raised` first."""
    _raised.append(signum)
    signal.default_int_handler(signum, frame)


def _number(text: str, *, positive: bool = False) -> float:
    from mobman.numbers import number_text  # the one conversion of numbers from files and options

    return number_text(text, positive=positive, error=argparse.ArgumentTypeError)


def _positive_float(text: str) -> float:
    return _number(text, positive=True)


def _non_negative_float(text: str) -> float:
    value = _number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must not be negative, got {text[:40]}")
    return value


def _fraction(text: str) -> float:
    value = _number(text)
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"must be in [0, 1), got {text[:40]}")
    return value


def _finite_float(text: str) -> float:
    return _number(text)


def _path(text: str, suffix: int = 0) -> str:
    """A path: not blank, no NUL byte, no name longer than the file system allows (``suffix``: bytes mobman adds)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must be a path, got {text!r}")
    if "\0" in text:
        raise argparse.ArgumentTypeError("the path contains a NUL byte")
    from mobman.errors import OutputError
    from mobman.files.output import check_length

    try:
        check_length(Path(text), "the path", suffix)
    except OutputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _out_directory(text: str) -> str:
    from mobman.files.output import DIRECTORY_SUFFIX

    return _path(text, DIRECTORY_SUFFIX)


def _out_file(text: str) -> str:
    from mobman.files.output import FILE_SUFFIX

    return _path(text, FILE_SUFFIX)


def _whole(text: str, minimum: int, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text[:40]!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"{what}, got {value}")
    return value


def _positive_int(text: str) -> int:
    return _whole(text, 1, "must be at least 1")


def _grid_points(text: str) -> int:
    return _whole(text, 3, "the grid needs at least 3 points")


def _captured(caught: list[warnings.WarningMessage]) -> list[str]:
    from mobman.errors import MobmanWarning

    return [str(w.message) for w in caught if issubclass(w.category, MobmanWarning)]


def _warn(lines: Sequence[str]) -> None:
    for line in lines:
        print(f"warning: {line}", file=sys.stderr)


def check_directory(out: Path, inputs: Sequence[str | Path] = ()) -> None:
    """:func:`mobman.files.output.check_directory`, before a command computes anything."""
    from mobman.files.output import check_directory as check

    check(out, inputs)


def _cmd_paper(args: argparse.Namespace) -> int:
    from mobman.robot.robot import load_robot  # Pinocchio: loaded before the figure workers fork, which share it

    check_directory(Path(args.out))
    robot = load_robot()
    from mobman.report.drawing import drawing, formats

    kinds = formats(args.svg)
    with drawing(kinds=kinds) as figures:  # the workers load matplotlib while the studies run; each study's figures
        from mobman.files.output import write_directory  # start when it is done
        from mobman.paper.pages import paper_files, platform_recipes, study_recipes
        from mobman.paper.study import PLATFORMS, TOTAL_TIME, run_paper_study, summary_table

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            study = run_paper_study(dt=args.dt, platform=args.platform, robot=robot, max_samples=args.max_samples)
        for recipe in study_recipes(study):
            figures.draw(*recipe)
        by_platform = {args.platform: study}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the comparison study's own slip is shown in its figure
            for other in PLATFORMS:
                if other != args.platform:
                    by_platform[other] = run_paper_study(dt=args.dt, platform=other, robot=robot)
        by_platform = {name: by_platform[name] for name in PLATFORMS}
        for recipe in platform_recipes(by_platform):
            figures.draw(*recipe)
        files = paper_files(study, by_platform, figures)
    out = Path(args.out)
    write_directory(out, files)
    n = len(next(iter(study.results.values())).motion.t)
    print(f"mobman paper: {args.platform} platform motion, dt={args.dt} s, {n} samples over {TOTAL_TIME} s")
    print(summary_table(study))
    _warn(_captured(caught))
    print(f"wrote {len(files)} files to {out}/: open {out / 'index.html'}")
    return 0


def _bag_source(args: argparse.Namespace) -> Any:
    from mobman.ros.recording import BagSource
    from mobman.ros.resample import paired_smoothing

    smoothing = paired_smoothing(args.smoothing, args.lam, args.window)
    options = {k: getattr(args, k) for k in ("joint_topic", "odom_topic", "odom_frame", "base_frame", "start", "end",
                                             "dt", "max_gap", "slip_tolerance")}  # fmt: skip
    return BagSource(Path(args.bag), smoothing=smoothing, ignore=tuple(args.ignore_joint), **options)


def _cmd_torques_bag(args: argparse.Namespace) -> int:
    from mobman.errors import ScenarioError
    from mobman.ros.recording import load_recording

    if args.scenario is not None:
        raise ScenarioError(f"give a scenario ({args.scenario}) or --bag, not both (a scenario's [source] names a bag)")
    if args.robot is None:
        raise ScenarioError("--bag needs --robot: 'paper', an example-robot-data name or a URDF path")
    check_directory(Path(args.out), [args.bag])
    from mobman.robot.robot import load_robot

    robot = load_robot(args.robot, **_load_options(args))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        recording = load_recording(_bag_source(args), robot, max_samples=args.max_samples)
        return _write_bag_run(args, recording, None, caught)


def _write_bag_run(args: argparse.Namespace, recording: Any, base: Any, caught: list[Any]) -> int:
    """The torques, files and summary of a recorded run (``--bag``, or a scenario's ``[source]``)."""
    import dataclasses

    from mobman.files.output import write_directory
    from mobman.ros.run import bag_files, run_bag

    run = run_bag(recording, base, _captured(caught))  # the library's warnings join the verdict
    run = dataclasses.replace(run, scenario=_with_svg(run.scenario, args))
    summary = run.summary
    if args.strict:
        summary.raise_for_strict()
    out = Path(args.out)
    files = bag_files(dataclasses.replace(run, summary=summary), max_frames=args.max_samples)
    write_directory(out, files)
    print(summary.text, end="")
    _warn(summary.warnings)
    print(f"wrote {len(files)} files to {out}/: open {out / 'index.html'}")
    return 0


def _cmd_torques(args: argparse.Namespace) -> int:
    if args.bag is not None:
        return _cmd_torques_bag(args)
    from mobman.errors import ScenarioError

    if args.scenario is None:
        raise ScenarioError("the scenario file is required (or a recorded run: --bag BAG --robot ROBOT)")
    from mobman.dynamics.inverse import torques  # Pinocchio: loaded before the figure workers fork, which share it

    check_directory(Path(args.out), [args.scenario])
    from mobman.report.drawing import drawing as figure_workers
    from mobman.report.drawing import formats

    kinds = formats(args.svg)  # the workers load matplotlib while the scenario loads and the dynamics run
    with figure_workers(kinds=kinds) as figures:
        from mobman.files.output import write_directory
        from mobman.report.pages import scenario_files
        from mobman.report.summary import motion_summary
        from mobman.ros.scenario import load_any_scenario

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            scenario, recording = load_any_scenario(args.scenario, max_samples=args.max_samples,
                                                    robot_options=_load_options(args))  # fmt: skip
            scenario = _with_svg(scenario, args)
            result = None if recording is not None else torques(scenario.robot, scenario.motion())
        if result is not None:
            verdict = scenario.verdict(result, _captured(caught))
            if args.strict:
                verdict.raise_for_strict()
            summary = motion_summary(verdict, f"mobman torques: scenario {scenario.source}", scenario.held)
            with warnings.catch_warnings(record=True) as drawing:  # the animation's (a missing mesh drawn otherwise)
                warnings.simplefilter("always")
                files = scenario_files(summary, scenario.source, scenario.outputs, max_frames=args.max_samples,
                                       figures=figures)  # fmt: skip
    if result is None:  # a recorded run, written once the workers above are gone (its own draw its figures)
        with warnings.catch_warnings(record=True) as later:
            warnings.simplefilter("always")
            later[:0] = caught
            return _write_bag_run(args, recording, scenario, later)
    out = Path(args.out)
    write_directory(out, files)
    print(summary.text, end="")
    _warn(summary.warnings)
    _warn(_captured(drawing))
    print(f"wrote {len(files)} files to {out}/: open {out / 'index.html'}")
    return 0


def _with_svg(scenario: Any, args: argparse.Namespace) -> Any:
    """The scenario, writing its figures as SVG too when ``--svg`` is given (or its ``[outputs] svg`` is true)."""
    import dataclasses

    return dataclasses.replace(scenario, svg=True) if args.svg and not scenario.svg else scenario


def _svg_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--svg", action="store_true", help="write the figures as SVG too (default: PNG only)")


def _load_options(args: argparse.Namespace) -> dict[str, Any]:
    """The robot load options given on the command line (``--wheels``...), as load_robot's keywords."""
    options: dict[str, Any] = {}
    if args.wheels is not None:
        options["wheels"] = tuple(args.wheels)
    if args.passive is not None:
        options["passive"] = tuple(args.passive)
    if getattr(args, "base", None) is not None:
        options["base"] = args.base
    for key, name in (("wheel_radius", "wheel_radius"), ("track", "wheel_track"), ("reference_offset",) * 2):
        if getattr(args, name) is not None:
            options[key] = getattr(args, name)
    return options


def _result_robot(args: argparse.Namespace) -> Any:
    """The robot of ``args.result``: the sidecar's, with --robot replacing its path and load options replacing its."""
    from mobman.files.results import sidecar_robot

    return sidecar_robot(Path(args.result), args.robot, _load_options(args))


def _cmd_retime(args: argparse.Namespace) -> int:
    from mobman.files.output import write_directory
    from mobman.retime.reachability import RetimeError
    from mobman.retime.report import retime_outputs, run_retime, summary_text  # matplotlib only when retiming
    from mobman.ros.scenario import load_any_scenario

    if args.jerk_scale != 1.0 and not args.jerk_bounded:
        raise RetimeError(
            f"--jerk-scale {args.jerk_scale:g} sets the jerk limits of --jerk-bounded: add --jerk-bounded"
        )
    if args.no_ground and (args.tip_margin or args.friction_margin):
        given = "--tip-margin" if args.tip_margin else "--friction-margin"
        raise RetimeError(f"{given} is a ground condition and --no-ground turns them off: give one or the other")
    check_directory(Path(args.out), [args.scenario])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scenario, _ = load_any_scenario(args.scenario, max_samples=args.max_samples,
                                        robot_options=_load_options(args))  # fmt: skip
        scenario = _with_svg(scenario, args)
        run = run_retime(scenario, grid=args.grid, margin=args.margin, jerk_bounded=args.jerk_bounded,
                         max_samples=args.max_samples, ground=not args.no_ground, tip_margin=args.tip_margin,
                         friction_margin=args.friction_margin, allow_unlimited=args.allow_unlimited,
                         jerk_scale=args.jerk_scale)  # fmt: skip
        files, broken = retime_outputs(run)
    out = Path(args.out)
    if broken and not args.keep_violating:
        print(summary_text(run), end="")
        _warn(_captured(caught))
        more = f" (and {len(broken) - 1} more)" if len(broken) > 1 else ""
        print(f"mobman: error: the retimed motion breaks a limit: {broken[0]}{more}; nothing written "
              "(--keep-violating writes it anyway)", file=sys.stderr)  # fmt: skip
        return 1
    write_directory(out, files)
    print(summary_text(run), end="")
    for line in broken:
        print(f"!! BREAKS: {line} (written: --keep-violating)")
    print(f"wrote {len(files)} files to {out}/: open {out / 'index.html'}" if "index.html" in files
          else f"wrote {len(files)} files to {out}/")  # fmt: skip
    _warn(_captured(caught))
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    from mobman.files.output import write_file
    from mobman.files.results import read_result
    from mobman.report.view import view_result

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = read_result(Path(args.result), _result_robot(args), allow_inconsistent=args.allow_inconsistent)
        page = view_result(result, max_frames=args.max_samples)
    write_file(Path(args.out), page)
    print(f"wrote {args.out}")
    _warn(_captured(caught))
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from mobman.files.output import write_directory
    from mobman.files.results import layout, read_result, sidecar_path
    from mobman.simulation.forward import SimulationOptions
    from mobman.simulation.replay import needed_columns, replay

    check_directory(Path(args.out), [args.result, sidecar_path(Path(args.result))])
    with warnings.catch_warnings(record=True) as caught:  # the robot's, reloaded: said as torques says them
        warnings.simplefilter("always")
        robot = _result_robot(args)
        track = None if args.pd is None else (args.pd[0], args.pd[1])
        required = needed_columns(layout(robot), track is not None) if robot is not None else ()
        result = read_result(Path(args.result), robot, required, allow_inconsistent=args.allow_inconsistent)
        options = SimulationOptions(rtol=args.rtol, atol=args.rtol * 1e-2, saturate=args.saturate,
                                    max_evaluations=args.max_evaluations, max_seconds=args.max_seconds)  # fmt: skip
        done = replay(result, options, track, args.tolerance)
    out = Path(args.out)
    write_directory(out, done.files())
    verdict = done.verdict()
    for line in done.report():
        if line == verdict and done.diverges:  # a replay that does not follow its plan is a warning
            print(f"warning: {line}", file=sys.stderr)
        else:
            print(line)
    print(f"wrote {out / 'simulated.csv'}, simulated.json and summary.txt")
    _warn(_captured(caught))
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from mobman.files.results import read_csv, read_result
    from mobman.robot.robot import load_robot
    from mobman.ros.trajectory import check_export_name, motion_of_plan, motion_of_result, write_export

    check_export_name(Path(args.out), args.format)  # before the result is read
    with warnings.catch_warnings(record=True) as caught:  # the robot's, reloaded: said as torques says them
        warnings.simplefilter("always")
        if args.joints:  # a mobman plan --csv profile: its axes are these joints (--robot's, checked); no platform
            columns = read_csv(Path(args.result), ("t", "axis_1", "axis_1_dot", "axis_1_ddot"))
            named = None if args.robot is None else load_robot(args.robot)
            motion, robot = motion_of_plan(columns, tuple(args.joints), args.result, named), None
        else:
            result = read_result(Path(args.result), None if args.robot is None else load_robot(args.robot))
            motion, robot = motion_of_result(result), result.robot
        written = write_export(motion, robot, Path(args.out), args.format, args.result)
    what = "/joint_trajectory (trajectory_msgs/JointTrajectory)"
    if robot is not None:
        what += ", /cmd_vel (geometry_msgs/TwistStamped), /plan (nav_msgs/Path)"
    where = f"{args.out}/: {', '.join(written)}" if args.format == "yaml" else f"the {args.format} bag {args.out}"
    print(f"wrote {what} to {where}")
    _warn(_captured(caught))
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from mobman.analysis.contact.geometry import contact_info
    from mobman.robot.robot import load_robot, robot_info

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = load_robot(args.robot, **_load_options(args))
    print(robot_info(robot))
    print("\n".join(contact_info(robot)))
    _warn(_captured(caught))
    return 0


def _axes_option(name: str, values: list[float], n: int) -> list[float]:
    from mobman.errors import TrajectoryError

    if len(values) not in (1, n):
        axes = "1 axis: give one value" if n == 1 else f"{n} axes: give one value for all or one per axis"
        raise TrajectoryError(f"--{name} gives {len(values)} values for {axes}")
    return values


def _cmd_plan(args: argparse.Namespace) -> int:
    import json

    import numpy as np

    from mobman import memory
    from mobman.errors import TrajectoryError
    from mobman.files.output import write_file
    from mobman.files.results import csv_chunks
    from mobman.motion import MAX_SAMPLES, time_grid
    from mobman.trajectories import soft_motion

    n = len(args.start)
    if len(args.goal) != n:
        raise TrajectoryError(f"--start gives {n} axes and --goal {len(args.goal)}: give one value per axis to both")
    if args.independent and args.duration is not None:
        raise TrajectoryError("--independent plans each axis as fast as it can; it cannot go with --duration")
    limits = {k: _axes_option(k, getattr(args, k), n) for k in ("jmax", "amax", "vmax", "v0", "a0", "vf", "af")}
    if args.duration is not None and args.duration > MAX_PLAN_DURATION:
        raise TrajectoryError(f"--duration {args.duration:g} s is more than {MAX_PLAN_DURATION:g} s (32 years): "
                              "give it in seconds")  # fmt: skip
    traj = soft_motion(args.start, args.goal, **limits, duration=args.duration, synchronize=not args.independent)
    if traj.duration > MAX_PLAN_DURATION:  # consistent, but no machine moves that long: units, most likely
        raise TrajectoryError(f"the profile lasts {traj.duration:.3g} s, more than {MAX_PLAN_DURATION:g} s (32 years): "
                              "check the units of --jmax, --amax, --vmax and of the distance")  # fmt: skip
    if args.csv is not None:
        budget = args.max_samples or MAX_SAMPLES
        if traj.duration > args.dt:
            t = time_grid(traj.duration, args.dt, budget)
        else:  # a profile shorter than one step: its two ends
            t = np.array([0.0, traj.duration]) if traj.duration > 0 else np.zeros(1)
        if t[-1] < traj.duration:
            t = np.append(t, traj.duration)
        memory.check(len(t) * (1 + 4 * n) * 8 * CSV_COPIES, f"{len(t)} samples of {n} axes for --csv")
        pos, vel, acc, jerk = traj.at(t)
        columns = {"t": t}
        for i in range(traj.n_axes):
            for suffix, values in (("", pos), ("_dot", vel), ("_ddot", acc), ("_dddot", jerk)):
                columns[f"axis_{i + 1}{suffix}"] = values[:, i]
        write_file(Path(args.csv), csv_chunks(columns))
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


def _cmd_compile(args: argparse.Namespace) -> int:
    """``mobman compile``: build (or find) the compiled planner's library and check it; waits for the build."""
    import time

    from mobman.errors import DependencyError
    from mobman.trajectories.jerk import compiled, planner

    path = compiled.library_path()
    existed = path.is_file()
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ok = planner.load()
    if not ok:
        why = str(caught[-1].message) if caught else "MOBMAN_PLANNER=python keeps the Python planner"
        prefix = "the planner was not compiled"
        line = why if why.startswith(prefix) else f"{prefix}: {why}"  # the planner's warning says it already
        if "cannot write" in why:
            line += (" (the cache folder: $MOBMAN_CACHE_DIR, else $NUMBA_CACHE_DIR/mobman, $XDG_CACHE_HOME/mobman "
                     "or ~/.cache/mobman)")  # fmt: skip
        raise DependencyError(line)
    how = "found" if existed else f"built in {time.perf_counter() - start:.1f} s"
    print(f"compiled planner {how}: {path}")
    _warn([] if existed else [f"the build: {line}" for line in compiled.build_warnings()])
    removed = compiled.clean_cache()
    if removed:
        print(f"removed {len(removed)} files of old builds from {compiled.cache_dir()}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    """``mobman sweep``: a thin shell over mobman.sweep.run (imported here: pyarrow and dask only when sweeping)."""
    from mobman.errors import DependencyError

    try:
        from mobman.sweep.report import kept_case_files, write_sweep
        from mobman.sweep.run import SweepOptions, run_sweep
        from mobman.sweep.spec import SweepError, load_sweep
    except ImportError as exc:
        raise DependencyError(f"mobman sweep needs pyarrow ({exc}): pip install 'mobman[sweep]'") from exc

    sweep = load_sweep(args.sweep)
    check_directory(Path(args.out), [args.sweep])
    bad = [k for k in args.keep if not 0 <= k < len(sweep.cases)]
    if bad:
        raise SweepError(f"--keep {bad[0]}: the sweep has cases 0 to {len(sweep.cases) - 1}")
    kept = kept_case_files(sweep, args.keep, args.max_samples)  # a case that cannot be kept: known now
    scheduler = args.scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    workers = args.workers
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if not scheduler and workers > cores:
        print(f"mobman sweep: note: --workers {workers} capped at the {cores} CPU(s) of this machine", file=sys.stderr)
        workers = cores
    options = SweepOptions(
        workers=workers, scheduler=scheduler, chunk_size=args.chunk_size, resume=args.resume,
        progress=True if args.progress else None, max_samples=args.max_samples,
        notify=lambda line: print(f"mobman sweep: {line}", file=sys.stderr),
    )  # fmt: skip
    try:
        run = run_sweep(sweep, args.out, options)
    except KeyboardInterrupt as exc:
        from mobman.sweep.run import staging_dir

        number = exc.signum if isinstance(exc, Terminated) else int(signal.SIGINT)
        print(f"mobman sweep: interrupted ({signal.Signals(number).name}); finished chunks are kept in "
              f"{staging_dir(Path(args.out))}/: rerun with --resume", file=sys.stderr)  # fmt: skip
        return 128 + number
    paths = write_sweep(run, args.out, csv=args.csv, figures=not args.no_figures, kept=kept)
    ok = sum(run.table.column("ok").to_pylist())
    where = f"Dask scheduler {scheduler}" if scheduler else f"{run.workers} local worker(s)"
    rate = run.computed / run.wall if run.wall > 0 else float("inf")
    busy = f", workers busy {100 * run.busy / (run.workers * run.wall):.0f} %" if run.wall > 0 and run.computed else ""
    print(f"mobman sweep: {len(sweep.cases)} cases, computed {run.computed} ({run.reused} from an earlier run) "
          f"in {run.chunks} chunks on {where}, {run.wall:.1f} s ({rate:.1f} cases/s, "
          f"{rate / run.workers:.1f} per worker{busy})")  # fmt: skip
    print(f"feasible {ok} of {len(sweep.cases)}; wrote {len(paths)} files to {args.out}/ (summary.txt, sweep.parquet)")
    if run.failed_chunks:
        print(f"warning: {run.failed_chunks} chunk(s) could not be computed (their worker died twice): their rows "
              "are errors; rerun with --resume to compute them again", file=sys.stderr)  # fmt: skip
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse that reads '-1e3' as a number, not as an option, and reports a usage error on one line."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$", re.I)

    def error(self, message: str) -> Any:
        from mobman.errors import shown

        line = " ".join(message.split())
        if len(line) > 200:
            line = shown(line)
        self.exit(2, f"mobman: error: {line} (see {self.prog} --help)\n")  # one form for every error


def _bag_options(parser: argparse.ArgumentParser) -> None:
    """``mobman torques --bag``: a recorded run (rosbag2) instead of a scenario (docs/ros2.md)."""
    bag = parser.add_argument_group("a recorded run (ROS 2 bag, needs mobman[ros]; see docs/ros2.md)")
    bag.add_argument("--bag", type=_path, help="a rosbag2 directory (SQLite or MCAP) to read instead of a scenario")
    bag.add_argument("--robot", help="the robot of the bag: 'paper', an example-robot-data name or a URDF path")
    bag.add_argument("--joint-topic", default="/joint_states", help="sensor_msgs/JointState topic (/joint_states)")
    bag.add_argument("--odom-topic", default="/odom",
                     help="nav_msgs/Odometry topic, or a tf2_msgs/TFMessage topic such as /tf (/odom)")  # fmt: skip
    bag.add_argument("--odom-frame", default="odom", help="parent frame of the /tf transform read (odom)")
    bag.add_argument("--base-frame", help="child frame of the /tf transform read (default: the URDF's root link)")
    bag.add_argument("--start", type=_finite_float, help="window start [s after the first stamp]")
    bag.add_argument("--end", type=_finite_float, help="window end [s after the first stamp]")
    bag.add_argument("--dt", type=_positive_float, help="grid step [s] (default: the joint topic's median period)")
    bag.add_argument("--smoothing", choices=("spline", "savgol"), default="spline",
                     help="spline: cubic smoothing spline, lam by cross-validation (default); "
                          "savgol: Savitzky-Golay")  # fmt: skip
    bag.add_argument("--lam", type=_positive_float, help="the smoothing spline's penalty (default: cross-validation)")
    bag.add_argument("--window", type=_positive_float, help="Savitzky-Golay window [s] (default 0.1, >= 7 samples)")
    bag.add_argument("--max-gap", type=_positive_float, default=0.5,
                     help="longest gap between messages that is bridged [s] (0.5); longer is refused")  # fmt: skip
    bag.add_argument("--ignore-joint", action="append", default=[], metavar="NAME",
                     help="a joint on the topic that the URDF does not have, to leave out (repeatable)")  # fmt: skip
    bag.add_argument("--slip-tolerance", type=_positive_float, default=0.01,
                     help="no-slip tolerance of a recorded run [m/s] (0.01)")  # fmt: skip


def _robot_options(parser: argparse.ArgumentParser, what: str, track: bool = True) -> None:
    """The load options every command that loads a robot takes; ``what``: what they replace.

    ``track``: also as ``--track`` (simulate's ``--track KP KD`` is its tracking controller: there the wheel
    track is ``--wheel-track`` only).
    """
    group = parser.add_argument_group("robot loading", f"replace {what}")
    group.add_argument("--wheels", nargs=2, metavar=("LEFT", "RIGHT"), help="the driven wheels' joint names")
    group.add_argument("--passive", nargs="+", metavar="JOINT", help="joints no motor drives (locked, not actuators)")
    group.add_argument("--base", metavar="KIND", help="the base's kind where the URDF cannot say it: differential, "
                       "mecanum, skid_steer, steered or caster")  # fmt: skip
    group.add_argument("--wheel-radius", type=_positive_float, metavar="M", help="the driven wheels' radius [m]")
    group.add_argument(*(("--track", "--wheel-track") if track else ("--wheel-track",)), dest="wheel_track",
                       type=_positive_float, metavar="M",
                       help="the distance between the wheels' contact points [m]")  # fmt: skip
    group.add_argument("--reference-offset", type=_finite_float, metavar="M",
                       help="l_G: F this far ahead of the wheel axle's midpoint [m]")  # fmt: skip


def _max_samples(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--max-samples", type=_positive_int, default=None, metavar="N", help=MAX_SAMPLES_HELP)


def _size(text: str) -> int:
    from mobman.memory import parse_size

    try:
        return parse_size(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _max_memory(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--max-memory", type=_size, default=None, metavar="BYTES",
                        help="largest memory a run may estimate it needs, e.g. 4G (default 2G)")  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="mobman", description="Dynamics and jerk-bounded planning of non-holonomic mobile manipulators."
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    paper = sub.add_parser("paper", help="reproduce the paper's study: wheel and hub torques of both trajectories")
    paper.add_argument(
        "--out", type=_out_directory, default="paper-results", help="output directory (default: paper-results)"
    )
    paper.add_argument("--dt", type=_positive_float, default=0.01, help="time step [s] (default: 0.01)")
    paper.add_argument(
        "--platform",
        choices=("published", "feasible"),
        default="published",
        help="published: the paper's x=y=0.1t, phi=0.15t^2 (slips); feasible: heading from Eq. (1)",
    )
    _max_samples(paper)
    _svg_option(paper)
    paper.set_defaults(func=_cmd_paper)

    torq = sub.add_parser("torques", help="wheel and joint efforts of a scenario file (TOML)")
    torq.add_argument("scenario", nargs="?", type=_path, help="the scenario file (or --bag)")
    torq.add_argument(
        "--out",
        type=_out_directory,
        required=True,
        help="output directory (result.csv + .json, summary, figures, pages)",
    )
    torq.add_argument("--strict", action="store_true", help="exceeded limits, slip or a cut-off profile are errors")
    _bag_options(torq)
    _max_samples(torq)
    _svg_option(torq)
    _robot_options(torq, "the scenario's keys")
    torq.set_defaults(func=_cmd_torques)

    view = sub.add_parser("view", help="write a self-contained HTML animation of a result file")
    view.add_argument("result", type=_path, help="a result CSV written by mobman (its .json sidecar names the robot)")
    view.add_argument("--out", type=_out_file, required=True, help="the HTML file to write")
    view.add_argument("--robot", help="the robot to use instead of the sidecar's ('paper', a name or a URDF path); "
                      "the sidecar's load options are kept")  # fmt: skip
    _allow_inconsistent(view)
    _max_samples(view)
    _robot_options(view, "the sidecar's load options")
    view.set_defaults(func=_cmd_view)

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
    plan.add_argument("--csv", type=_out_file, help="write samples (t, axis_i, axis_i_dot, _ddot, _dddot) to this file")
    plan.add_argument("--dt", type=_positive_float, default=0.01, help="sample step for --csv [s] (default 0.01)")
    _max_samples(plan)
    plan.set_defaults(func=_cmd_plan)
    simulate_p = sub.add_parser("simulate", help="replay a result file's efforts through the constrained dynamics")
    simulate_p.add_argument(
        "result", type=_path, help="a result CSV written by mobman (its sidecar .json names the robot)"
    )
    simulate_p.add_argument(
        "--out", type=_out_directory, required=True, help="output directory (simulated.csv, .json, summary.txt)"
    )
    simulate_p.add_argument("--robot", help="'paper', an example-robot-data name or a URDF path instead of the "
                            "sidecar's (its load options are kept)")  # fmt: skip
    simulate_p.add_argument("--track", type=_finite_float, nargs=2, metavar=("KP", "KD"), dest="pd",
                            help="PD about the planned motion, gains scaled by each actuator's inertia "
                                 "[1/s^2, 1/s] (e.g. 400 40)")  # fmt: skip
    simulate_p.add_argument("--saturate", action="store_true", help="clip efforts at their limits (URDF, [limits])")
    simulate_p.add_argument("--rtol", type=_positive_float, default=1e-10, help="integrator tolerance (1e-10)")
    simulate_p.add_argument("--tolerance", type=_positive_float, default=1e-3,
                            help="largest deviation from the plan that still follows it [m or rad] (1e-3)")  # fmt: skip
    simulate_p.add_argument("--max-evaluations", type=int, default=200_000,
                            help="right-hand-side evaluations allowed (200000)")  # fmt: skip
    simulate_p.add_argument("--max-seconds", type=_positive_float, default=120.0,
                            help="wall-clock budget of the integration [s] (120)")  # fmt: skip
    _allow_inconsistent(simulate_p)
    _robot_options(simulate_p, "the sidecar's load options", track=False)
    simulate_p.set_defaults(func=_cmd_simulate)
    ret = sub.add_parser("retime", help="the fastest time law of a scenario's motion under the URDF limits")
    ret.add_argument("scenario", type=_path, help="the scenario file; its motion is the path (s = its time)")
    ret.add_argument(
        "--out",
        type=_out_directory,
        required=True,
        help="output directory (result.csv, summary.txt, figures, animation)",
    )
    ret.add_argument("--jerk-bounded", action="store_true",
                     help="a time law whose jerks stay within the scenario's (x --jerk-scale) instead, refined from "
                          "the uniform scaling q(k t)")  # fmt: skip
    ret.add_argument("--jerk-scale", type=_positive_float, default=1.0,
                     help="jerk limits of --jerk-bounded: this times each actuator's peak jerk in the scenario's "
                          "motion (default 1)")  # fmt: skip
    ret.add_argument("--margin", type=_positive_float, default=1.0,
                     help="fraction of each URDF effort and velocity limit used, in (0, 1] (default 1)")  # fmt: skip
    ret.add_argument("--grid", type=_grid_points, default=1000, help="grid points along the path (default 1000)")
    ret.add_argument("--tip-margin", type=_non_negative_float, default=0.0,
                     help="least distance of the ZMP inside the support polygon [m] (default 0)")  # fmt: skip
    ret.add_argument("--friction-margin", type=_fraction, default=0.0,
                     help="drive-wheel friction usage stays <= 1 - this, in [0, 1) (default 0)")  # fmt: skip
    ret.add_argument("--no-ground", action="store_true",
                     help="no tip-over, friction or wheel-load conditions (they apply by default when the robot "
                          "has a support polygon)")  # fmt: skip
    ret.add_argument("--allow-unlimited", action="store_true",
                     help="retime even when an actuator has neither an effort nor a velocity limit")  # fmt: skip
    ret.add_argument("--keep-violating", action="store_true",
                     help="write a retimed motion that breaks a limit or a ground condition (default: "
                          "exit 1)")  # fmt: skip
    _max_samples(ret)
    _svg_option(ret)
    _robot_options(ret, "the scenario's keys")
    ret.set_defaults(func=_cmd_retime)

    export = sub.add_parser("export", help="a result file's motion as ROS 2 messages: JointTrajectory, Twist, Path")
    export.add_argument("result", help="a result CSV of mobman torques or retime (its sidecar names the robot)")
    export.add_argument("--out", type=_path, required=True,
                        help="the bag directory to create (sqlite3, mcap), or the YAML files' directory")  # fmt: skip
    export.add_argument("--format", choices=("sqlite3", "mcap", "yaml"), default="sqlite3",
                        help="rosbag2 storage, or YAML as ros2 topic echo prints (default sqlite3)")  # fmt: skip
    export.add_argument("--robot", help="the robot to use instead of the sidecar's")
    export.add_argument("--joints", nargs="+", metavar="NAME",
                        help="the result is a mobman plan --csv profile: the joint of each axis, in order")  # fmt: skip
    export.set_defaults(func=_cmd_export)

    comp = sub.add_parser(
        "compile", help="build the compiled planner now (else a process builds it in the background while it plans)"
    )
    comp.set_defaults(func=_cmd_compile)
    info = sub.add_parser("info", help="what mobman finds in a robot: joints, wheels, masses, limits")
    info.add_argument("robot", help="'paper', a name of example-robot-data (tiago, tiago_no_hand) or a URDF path")
    _robot_options(info, "what mobman finds")
    info.set_defaults(func=_cmd_info)
    sweep = sub.add_parser("sweep", help="run many scenarios (a sweep file, TOML) into one table")
    sweep.add_argument("sweep", type=_path, help="the sweep file: base scenario, mode, [vary] key paths")
    sweep.add_argument(
        "--out", type=_out_directory, required=True, help="output directory (sweep.parquet, summary.txt, figures)"
    )
    sweep.add_argument("--workers", type=_positive_int, default=os.cpu_count() or 1,
                       help="local worker processes (default: one per CPU)")  # fmt: skip
    sweep.add_argument("--scheduler", help="run on this Dask scheduler, tcp://HOST:PORT (or DASK_SCHEDULER_ADDRESS)")
    sweep.add_argument("--resume", action="store_true", help="keep the rows of an interrupted run in --out")
    sweep.add_argument("--csv", action="store_true", help="also write sweep.csv")
    sweep.add_argument("--keep", type=int, nargs="+", default=[], metavar="CASE_ID",
                       help="write cases/CASE_ID/result.csv of these cases")  # fmt: skip
    sweep.add_argument("--chunk-size", type=_positive_int, help="cases per task (default: about 8 tasks per worker)")
    sweep.add_argument("--no-figures", action="store_true", help="skip the figures")
    sweep.add_argument("--progress", action="store_true", help="show the progress bar even when not on a terminal")
    _max_samples(sweep)
    sweep.set_defaults(func=_cmd_sweep)
    for command in sub.choices.values():
        _max_memory(command)
    return parser


def _allow_inconsistent(parser: argparse.ArgumentParser) -> None:
    """``--allow-inconsistent`` of the commands that read a result file for a look (view, simulate). ``export`` has
    none: what it writes goes to a robot's controllers, whose positions must be the integrals of their rates."""
    parser.add_argument("--allow-inconsistent", action="store_true",
                        help="use a file whose positions are not the integrals of their rates")  # fmt: skip


def _written(done: Sequence[object], shown: int = 3) -> str:
    """What an interrupted run wrote, in a line of bounded length (a sweep keeps a part file per chunk)."""
    if not done:
        return "nothing written"
    if len(done) <= shown:
        return f"wrote only {', '.join(str(p) for p in done)}"
    return f"wrote only {len(done)} files: {', '.join(str(p) for p in done[: shown - 1])}, ..., {done[-1]}"


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush does not fail on the closed pipe."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; returns the exit status (0 ok, 2 error, 128 + signal when interrupted).

    A signal that lands once the work is done (outputs written) still ends the run with its one line and
    128 + signal. Run as a program (``argv`` None), the signals are ignored once the status is known: the
    process is ending, and dying by the signal itself would leave no line.
    """
    global _late
    _late = None
    handlers: dict[int, Any] = {}
    try:
        status = _main(argv, handlers)
    finally:
        late, _late = _late, None
        for signum, handler in handlers.items():
            signal.signal(signum, signal.SIG_IGN if argv is None else handler)
    if status == 128 + signal.SIGINT or late:
        _forget_escaped_interrupt()
    if late:
        number = late[0]
        print(f"mobman: interrupted ({signal.Signals(number).name}) as the run ended; its outputs are complete",
              file=sys.stderr)  # fmt: skip
        return 128 + number
    return status


def _forget_escaped_interrupt() -> None:
    """Clear CPython's note that a KeyboardInterrupt escaped code run through ``PyRun_String`` (as extension modules
    run Python while they import): with it set, the interpreter ends by SIGINT itself at exit, even though mobman
    caught the interrupt and said its line (the status was -2, not 130, in 12 of 32 runs of export interrupted at
    1-2 s, while its libraries import). Running
    an empty string the same way clears it."""
    with contextlib.suppress(Exception):
        import ctypes

        ctypes.pythonapi.PyRun_SimpleString(b"")


def _writable(folder: Path) -> bool:
    """Whether ``folder`` can be created or written (its nearest existing parent is writable)."""
    for candidate in (folder, *folder.parents):
        if candidate.exists():
            return candidate.is_dir() and os.access(candidate, os.W_OK | os.X_OK)
    return False


def _matplotlib_folder() -> None:
    """Point matplotlib at a private temporary folder when its own (under HOME) cannot be written.

    Otherwise matplotlib prints its own lines about the folder it makes before mobman's; the folder goes at exit.
    """
    if "MPLCONFIGDIR" in os.environ:
        return
    home = Path(os.path.expanduser("~"))
    config = Path(os.environ.get("XDG_CONFIG_HOME") or home / ".config") / "matplotlib"
    cache = Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache") / "matplotlib"
    if _writable(config) and _writable(cache):
        return
    import atexit
    import shutil
    import tempfile

    folder = tempfile.mkdtemp(prefix="mobman-matplotlib-")
    os.environ["MPLCONFIGDIR"] = folder
    pid = os.getpid()

    def remove() -> None:
        if os.getpid() == pid:  # a forked child leaves its parent's folder alone
            shutil.rmtree(folder, ignore_errors=True)

    atexit.register(remove)


def _finishing(handlers: dict[int, Any]) -> None:
    """From here on, SIGTERM, SIGHUP and SIGINT are noted, not raised (:func:`_raise_terminated`)."""
    global _late
    _late = []
    with contextlib.suppress(ValueError):  # not the main thread
        handlers.setdefault(signal.SIGINT, signal.signal(signal.SIGINT, _raise_terminated))


def _main(argv: Sequence[str] | None, handlers: dict[int, Any]) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from mobman import memory
    from mobman.errors import MobmanError, shown
    from mobman.files import output

    memory.set_limit(getattr(args, "max_memory", None))
    _matplotlib_folder()
    before = len(output.written)
    _raised.clear()
    try:  # the handlers are installed inside: a signal that comes while they are is caught too
        for caught, handler in ((signal.SIGTERM, _raise_terminated), (signal.SIGHUP, _raise_terminated),
                                (signal.SIGINT, _interrupt)):  # fmt: skip
            try:
                if caught != signal.SIGINT or signal.getsignal(caught) is signal.default_int_handler:
                    handlers[caught] = signal.signal(caught, handler)
            except ValueError:  # not the main thread: leave signals alone
                pass
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # every result is checked for finiteness instead
            status = int(args.func(args))
        sys.stdout.flush()  # here, where a closed pipe is caught, not at exit
        _finishing(handlers)
        return status
    except BrokenPipeError:  # stdout's reader went away (mobman info ... | head): end quietly, as SIGPIPE would
        _quiet_stdout()
        return 128 + int(signal.SIGPIPE)
    except MobmanError as exc:
        print(f"mobman: error: {_first_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        if _raised:
            return _interrupted(_raised[0], output.written[before:])
        if exc.errno != errno.ENAMETOOLONG:
            raise
        where = shown(exc.filename) if exc.filename else "a path"
        print(f"mobman: error: cannot use {where}: the name is longer than the file system allows", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        return _interrupted(exc.signum if isinstance(exc, Terminated) else int(signal.SIGINT), output.written[before:])
    except Exception as exc:  # a ConstraintError that the library did not translate is one line too
        if _raised:  # the signal's exception, turned into another where it landed (an extension's import)
            return _interrupted(_raised[0], output.written[before:])
        constraint_errors = sys.modules.get("constraints.errors")  # never imported here: pinocchio is slow to load
        if constraint_errors is None or not isinstance(exc, constraint_errors.ConstraintError):
            raise
        print(f"mobman: error: {_first_line(exc)}", file=sys.stderr)
        return 2


def _interrupted(number: int, written: Sequence[object]) -> int:
    print(f"mobman: interrupted ({signal.Signals(number).name}); {_written(written)}", file=sys.stderr)
    return 128 + number


if __name__ == "__main__":
    sys.exit(main())
