"""Forward-simulation speed: simulated seconds per wall-clock second, beside inverse dynamics.

    python benchmarks/simulation.py

Replays the feasible paper study's torques (seventh-order trajectory,
3.5 s) through the constrained forward dynamics at the default tolerance,
and prints the simulated-to-wall-clock ratio beside the inverse-dynamics
throughput of the same motion (both formulations). TIAGo is not measured
yet: it needs the general URDF loader (its own issue).
"""

from __future__ import annotations

import time

import numpy as np

from mobman import load_robot, paper_torques, wheel_torques
from mobman.results import result_columns
from mobman.simulation import SimulationOptions, replay
from mobman.study import run_paper_study


def main() -> None:
    robot = load_robot()
    study = run_paper_study(dt=0.01, platform="feasible", robot=robot)
    result = study.results["poly7"]
    columns = result_columns(result)
    span = float(result.motion.t[-1] - result.motion.t[0])
    start = time.perf_counter()
    sim = replay(robot, columns, SimulationOptions())
    wall = time.perf_counter() - start
    deviation = np.max(np.abs(sim.q - result.motion.q))
    n = len(result.motion.t)
    start = time.perf_counter()
    for _ in range(20):
        paper_torques(robot, result.motion)
    t_a = (time.perf_counter() - start) / 20
    start = time.perf_counter()
    wheel_torques(robot, result.motion)
    t_b = time.perf_counter() - start
    print("paper robot, feasible study, 7th-order trajectory, 3.5 s")
    print(f"forward simulation (DOP853, rtol 1e-10): {span / wall:8.2f} simulated s per wall-clock s "
          f"({wall:.2f} s), largest deviation from the plan {deviation:.2g} m or rad")  # fmt: skip
    print(f"inverse dynamics (a), {n} samples:         {n / t_a:12,.0f} samples/s ({span / t_a:,.0f} simulated s/s)")
    print(f"inverse dynamics (b), {n} samples:         {n / t_b:12,.0f} samples/s ({span / t_b:,.0f} simulated s/s)")


if __name__ == "__main__":
    main()
