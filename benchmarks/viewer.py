"""Recording speed of the animation page, beside building the robot's visuals, which every recording does first.

    python benchmarks/viewer.py

Records the feasible paper study's soft-motion animation (3.5 s) and
TIAGo's arc (examples/tiago_arc.toml, 4 s, 28 meshes) in memory, with no
server, and prints the wall-clock time of each (median of 5), the frames
recorded per second and the page size, beside the time Pinocchio takes to
build the same visuals (``pin.buildGeomFromUrdfString``, meshes read by
assimp): the rest is the scene, the animation and the page. (Before the
recorder, the page came from a meshcat server subprocess: measured on the
same machine in one run, 5x slower for the paper robot and 1.5x for TIAGo.)
"""

from __future__ import annotations

import time
from functools import partial

import numpy as np
import pinocchio as pin

from mobman import load_robot
from mobman.dynamics.inverse import torques
from mobman.files.scenario import load_scenario
from mobman.paper.pages import ANIMATED
from mobman.paper.study import run_paper_study
from mobman.report.animation import FRAME_RATE, animation_html

REPEATS = 5


def _median_time(f) -> tuple[float, object]:
    times, out = [], None
    for _ in range(REPEATS):
        start = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), out


def main() -> None:
    paper = load_robot()
    scenario = load_scenario("examples/tiago_arc.toml")
    cases = [
        ("paper robot, feasible study, soft motion", paper, run_paper_study(platform="feasible").results[ANIMATED]),
        ("TIAGo arc (examples/tiago_arc.toml)", scenario.robot, torques(scenario.robot, scenario.motion())),
    ]
    for label, robot, result in cases:
        m = result.motion
        q, _, _ = robot.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
        wall, page = _median_time(partial(animation_html, robot, m.t, q))
        visuals = partial(pin.buildGeomFromUrdfString, robot.model, robot.urdf, pin.GeometryType.VISUAL)
        build, _ = _median_time(partial(visuals, package_dirs=list(robot.package_dirs)))
        frames = int((m.t[-1] - m.t[0]) * FRAME_RATE) + 1
        print(label)
        print(f"  record the page:       {wall:7.3f} s  ({frames / wall:,.0f} frames/s, {len(str(page)) / 1e6:.1f} MB)")
        print(f"  build the visuals:     {build:7.3f} s  ({build / wall:.0%} of the recording)")


if __name__ == "__main__":
    main()
