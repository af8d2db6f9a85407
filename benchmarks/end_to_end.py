"""End to end: wall time of `mobman paper` and `mobman torques examples/tiago_arc.toml`, beside their parts.

Each command runs in a fresh subprocess (start-up included), as a user runs it, several times (the
median is printed). Beside it, in the same run: a bare `python -c "import numpy"` start, and the
in-process time of the report's parts (dynamics, figures drawn by 1 and 2 worker processes, the
animation) so that a reader sees where the time goes. Goals (issue 11): `mobman paper` under 3 s,
`mobman torques examples/tiago_arc.toml` under 5 s.

    .venv/bin/python benchmarks/end_to_end.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOALS = {"mobman paper": 3.0, "mobman torques examples/tiago_arc.toml": 5.0}


def _wall(cmd: list[str], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            subprocess.run([*cmd, "--out", str(Path(tmp) / "out")] if "mobman" in cmd else cmd, cwd=ROOT,
                           check=True, capture_output=True)  # fmt: skip
            times.append(time.perf_counter() - start)
    return statistics.median(times)


def _timed(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    py = sys.executable
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} (1 min)")
    base = _wall([py, "-c", "import numpy"], args.repeat)
    label = 'python -c "import numpy"'
    print(f"{label:<44} {base:7.2f} s  (baseline)")
    for label, cmd in (
        ("mobman paper", [py, "-m", "mobman", "paper"]),
        ("mobman torques examples/tiago_arc.toml", [py, "-m", "mobman", "torques", "examples/tiago_arc.toml"]),
    ):
        wall = _wall(cmd, args.repeat)
        goal = GOALS[label]
        verdict = "met" if wall <= goal else "not met"
        print(f"{label:<44} {wall:7.2f} s  {wall / base:5.1f}x the baseline; goal < {goal:g} s: {verdict}")

    warnings.simplefilter("ignore")
    from mobman.paper.pages import _figures
    from mobman.paper.study import PLATFORMS, run_paper_study
    from mobman.report.figures import render_files
    from mobman.report.pages import result_animation
    from mobman.robot.robot import load_robot

    robot = load_robot()
    by = {p: run_paper_study(platform=p, robot=robot) for p in PLATFORMS}
    study = by["published"]
    print("parts of `mobman paper`, in process:")
    print(
        f"  {'both studies (dynamics, 2 x 2 trajectories)':<44} "
        f"{_timed(lambda: [run_paper_study(platform=p, robot=robot) for p in PLATFORMS], args.repeat):7.3f} s"
    )
    for workers in (1, 2):
        t = _timed(lambda w=workers: render_files(_figures(study, by, robot), w), args.repeat)
        print(f"  {f'8 figures, PNG + SVG, {workers} worker(s)':<44} {t:7.3f} s")
    anim = _timed(lambda: result_animation(robot, study.results["soft_motion"]), args.repeat)
    print(f"  {'animation.html':<44} {anim:7.3f} s")


if __name__ == "__main__":
    main()
