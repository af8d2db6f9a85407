"""End to end: `mobman torques examples/tiago_arc.toml` and `mobman paper` against importing their dependencies.

Each command runs in a fresh process (start-up included), as a user runs it, and so does the baseline: a
bare ``python -c "import pinocchio, scipy..., matplotlib..., meshcat..."`` of the modules the commands
load. The three take turns, ``--repeat`` rounds (load from other processes falls on all alike); each
figure is the median of its rounds, wall-clock and CPU (user + system, the command's worker processes
included). Goal (issue 23): each command within GOAL times the baseline's wall-clock time. With
``--before DIR`` (another checkout, say ``git archive`` of the commit before a change), its two commands
run in the same rounds too.

Then, in this process, where the time of a report goes: the dynamics, the figures drawn here one after
the other (their build, layout and each format: the SVG is drawn only with ``--svg``), and the animation
(building the visuals, the rest). Read the CPU columns on a shared machine: wall-clock ratios there are
mostly time spent waiting for a core.

    python benchmarks/end_to_end.py [--repeat 5] [--before DIR]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOAL = 2.0
IDLE_LOAD = 0.25  # load average per core below which the machine counts as idle
IMPORTS = (
    "import pinocchio, scipy.interpolate, scipy.integrate, scipy.optimize, matplotlib.figure, "
    "matplotlib.backends.backend_agg, matplotlib.backends.backend_svg, meshcat.geometry, meshcat.animation"
)


def _env(tree: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(tree)  # that checkout's mobman, whatever is installed
    return env


def _run(cmd: list[str], out: bool, tree: Path = ROOT) -> tuple[float, float]:
    """Wall-clock and CPU seconds [s] of one fresh process (its children included)."""
    with tempfile.TemporaryDirectory() as tmp:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([*cmd, "--out", str(Path(tmp) / "out")] if out else cmd, cwd=tree, env=_env(tree),
                       check=True, capture_output=True)  # fmt: skip
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _timed(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return statistics.median(times)


def commands(repeat: int, before: Path | None) -> None:
    py = sys.executable
    torques_cmd = [py, "-m", "mobman", "torques", "examples/tiago_arc.toml"]
    runs = {
        "imports (baseline)": ([py, "-c", IMPORTS], False, ROOT),
        "mobman torques examples/tiago_arc.toml": (torques_cmd, True, ROOT),
        "mobman paper": ([py, "-m", "mobman", "paper"], True, ROOT),
    }
    if before is not None:  # another checkout (the code before a change), in the same rounds
        runs["before: mobman torques examples/tiago_arc.toml"] = (torques_cmd, True, before)
        runs["before: mobman paper"] = ([py, "-m", "mobman", "paper"], True, before)
    walls: dict[str, list[float]] = {k: [] for k in runs}
    cpus: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(repeat):
        for label, (cmd, out, tree) in runs.items():
            wall, cpu = _run(cmd, out, tree)
            walls[label].append(wall)
            cpus[label].append(cpu)
    base = statistics.median(walls["imports (baseline)"])
    base_cpu = statistics.median(cpus["imports (baseline)"])
    print(f"fresh processes, median of {repeat} rounds taken in turns:")
    print(f"  {'':40} {'wall [s]':>9} {'x base':>7} {'CPU [s]':>8} {'x base':>7}")
    for label in runs:
        wall, cpu = statistics.median(walls[label]), statistics.median(cpus[label])
        print(f"  {label:40} {wall:9.2f} {wall / base:7.2f} {cpu:8.2f} {cpu / base_cpu:7.2f}")
    load = os.getloadavg()[0]
    for label in list(runs)[1:3]:
        wall = statistics.median(walls[label]) / base
        cpu = statistics.median(cpus[label]) / base_cpu
        print(f"GOAL {label}: within {GOAL:g}x the imports, wall {wall:.2f}x {_met(wall)}; "
              f"CPU {cpu:.2f}x {_met(cpu)}")  # fmt: skip
    idle = load < IDLE_LOAD * (os.cpu_count() or 1)
    print(
        f"(the goal is the wall-clock ratio on an idle machine; load average {load:.1f} now: "
        + ("idle enough, the wall ratio counts)" if idle else "not idle, read the CPU ratio; the wall one is noise)")
    )


def _met(ratio: float) -> str:
    return "met" if ratio <= GOAL else "NOT met"


def parts(repeat: int) -> None:
    warnings.simplefilter("ignore")
    sys.path.insert(0, str(ROOT))
    import pinocchio as pin

    VISUAL = pin.GeometryType.VISUAL  # noqa: N806

    from mobman.dynamics import torques
    from mobman.files.scenario import load_scenario
    from mobman.paper.pages import platform_recipes, study_recipes
    from mobman.paper.study import PLATFORMS, run_paper_study
    from mobman.report.animation import _visuals
    from mobman.report.drawing import _figure
    from mobman.report.figures import figure_files
    from mobman.report.pages import result_animation, scenario_recipes
    from mobman.report.summary import scenario_summary
    from mobman.report.visuals import drawable_urdf
    from mobman.robot import load_robot

    scenario = load_scenario(ROOT / "examples/tiago_arc.toml")
    result = torques(scenario.robot, scenario.motion())
    summary = scenario_summary(scenario, result, [])
    paper = load_robot()
    by = {p: run_paper_study(platform=p, robot=paper) for p in PLATFORMS}
    cases = {
        "mobman torques": (lambda: torques(scenario.robot, scenario.motion()),
                           scenario_recipes(summary), result, summary.contact),
        "mobman paper": (lambda: [run_paper_study(platform=p, robot=paper) for p in PLATFORMS],
                         study_recipes(by["published"]) + platform_recipes(by),
                         by["published"].results["soft_motion"], None),
    }  # fmt: skip
    _figure(*scenario_recipes(summary)[0][1:])  # fonts loaded, as the workers do first
    print(f"in this process, CPU seconds, median of {repeat} (the commands draw figures in workers beside the rest):")
    for label, (dynamics, recipes, animated, contact) in cases.items():
        robot = animated.robot
        print(f"  {label}")
        print(f"    {'dynamics':<36} {_timed(dynamics, repeat):7.3f} s")
        build = png = svg = 0.0
        for _, builder, args in recipes:
            t0 = time.process_time()
            fig = _figure(builder, args)
            t1 = time.process_time()
            figure_files(fig, ("png",))
            t2 = time.process_time()
            other = _figure(builder, args)
            t3 = time.process_time()
            figure_files(other, ("svg",))
            t4 = time.process_time()
            build, png, svg = build + t1 - t0, png + t2 - t1, svg + t4 - t3
        print(f"    {f'{len(recipes)} figures: build':<36} {build:7.3f} s")
        print(f"    {'  layout and PNG':<36} {png:7.3f} s")
        print(f"    {'  layout and SVG (only with --svg)':<36} {svg:7.3f} s")
        anim = _timed(lambda: result_animation(animated, contact=contact), repeat)  # noqa: B023
        dirs = list(robot.package_dirs)
        source = Path(robot.source)
        drawable = drawable_urdf(robot.urdf, tuple(dirs), source.parent if source.is_file() else None)
        visuals = _timed(lambda: _visuals(robot, drawable), repeat)  # noqa: B023
        assimp = _timed(lambda: pin.buildGeomFromUrdfString(robot.model, robot.urdf, VISUAL, package_dirs=dirs),  # noqa: B023
                        repeat)  # fmt: skip
        print(f"    {'animation.html':<36} {anim:7.3f} s  (of which building the visuals {visuals:.3f} s; "
              f"Pinocchio reading every mesh, as before, {assimp:.3f} s)")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--before", type=Path, help="another checkout, run in the same rounds (before a change)")
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} (1 min) at the start")
    commands(args.repeat, args.before)
    parts(max(args.repeat // 2, 1))
    print(f"load average {os.getloadavg()[0]:.1f} (1 min) at the end")


if __name__ == "__main__":
    main()
