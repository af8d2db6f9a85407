"""Forward-simulation speed: simulated seconds per wall-clock second, beside inverse dynamics.

    python benchmarks/simulation.py

Replays the feasible paper study's torques (seventh-order trajectory,
3.5 s) through the constrained forward dynamics at the default tolerance,
and prints the simulated-to-wall-clock ratio beside the inverse-dynamics
throughput of the same motion (both formulations). Then TIAGo (without
its hand: 12 actuators, wheel inertia, gravity) driving an arc while its arm
moves, for 1 s, at the default and at a looser tolerance. Open-loop torques
on a 3-D arm under gravity are unstable, so TIAGo's open-loop deviation is
printed as information, not as a round-trip figure. Last, the replay of
examples/tiago_arc.toml's 4 s result file as ``mobman simulate`` does it,
open loop and tracked (``--track 400 40``), at rtol 1e-6 and 1e-10 (the
default):
simulated seconds per wall-clock second, right-hand-side evaluations and the
largest deviation from the plan.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mobman import load_robot, paper_torques, sample_motion, soft_motion, time_grid
from mobman.dynamics.inverse import torques, wheel_solution
from mobman.files.results import ResultFile, layout, result_columns
from mobman.files.scenario import load_scenario
from mobman.paper.study import run_paper_study
from mobman.simulation.forward import SimulationOptions, simulate
from mobman.simulation.replay import replay
from mobman.trajectories import Unicycle


def main() -> None:
    robot = load_robot()
    study = run_paper_study(dt=0.01, platform="feasible", robot=robot)
    result = study.results["poly7"]
    columns = result_columns(result, layout(robot))
    span = float(result.motion.t[-1] - result.motion.t[0])
    start = time.perf_counter()
    sim = replay(ResultFile(Path("poly7.csv"), robot, layout(robot), columns), SimulationOptions()).simulation
    wall = time.perf_counter() - start
    deviation = np.max(np.abs(sim.q - result.motion.q))
    n = len(result.motion.t)
    start = time.perf_counter()
    for _ in range(20):
        paper_torques(robot, result.motion)
    t_a = (time.perf_counter() - start) / 20
    start = time.perf_counter()
    wheel_solution(robot, result.motion)
    t_b = time.perf_counter() - start
    print("paper robot, feasible study, 7th-order trajectory, 3.5 s")
    print(f"forward simulation (DOP853, rtol 1e-10): {span / wall:8.2f} simulated s per wall-clock s "
          f"({wall:.2f} s), largest deviation from the plan {deviation:.2g} m or rad")  # fmt: skip
    print(f"inverse dynamics (a), {n} samples:         {n / t_a:12,.0f} samples/s ({span / t_a:,.0f} simulated s/s)")
    print(f"inverse dynamics (b), {n} samples:         {n / t_b:12,.0f} samples/s ({span / t_b:,.0f} simulated s/s)")

    tiago = load_robot("tiago_no_hand")
    n = len(tiago.arm_joints)
    arm = soft_motion(np.zeros(n), np.linspace(0.05, 0.4, n), jmax=2.0, amax=1.0, vmax=0.5)
    platform = Unicycle([0.0, 0.3, -0.05], [0.0, 0.2], tiago.reference_offset, (-0.1, 1.1))
    t = time_grid(1.0, 0.02)
    planned = torques(tiago, sample_motion(platform, arm, t))
    nu0 = np.concatenate([planned.wheel_rate[0], planned.motion.q_dot[0, 3:]])

    def tau(time_s: float) -> np.ndarray:
        return torques(tiago, sample_motion(platform, arm, [time_s, time_s + 1e-6])).tau[0]

    start = time.perf_counter()
    for _ in range(20):
        torques(tiago, planned.motion)
    t_id = (time.perf_counter() - start) / 20
    print(f"TIAGo (no hand), arc + arm soft motion, 1 s; inverse dynamics {len(t) / t_id:,.0f} samples/s")
    for rtol in (1e-10, 1e-8):
        start = time.perf_counter()
        options = SimulationOptions(rtol=rtol, atol=rtol / 100)
        sim = simulate(tiago, tau, t, planned.motion.q[0], nu0, options=options)
        wall = time.perf_counter() - start
        deviation = np.max(np.abs(sim.q - planned.motion.q))
        print(
            f"forward simulation (DOP853, rtol {rtol:g}): {1.0 / wall:8.3f} simulated s per wall-clock s "
            f"({wall:.2f} s), deviation {deviation:.2g}, largest slip residual {sim.residual.max():.2g} m/s"
        )
    tracking_replay()


def tracking_replay() -> None:
    """The 4 s TIAGo arc's result file replayed as `mobman simulate` does, open loop and tracked."""
    scenario = load_scenario(Path(__file__).resolve().parents[1] / "examples" / "tiago_arc.toml")
    robot = scenario.robot
    result = torques(robot, scenario.motion())
    file = ResultFile(Path("tiago-arc/result.csv"), robot, layout(robot), result_columns(result, layout(robot)))
    span = float(result.motion.t[-1] - result.motion.t[0])
    print(f"TIAGo arc (examples/tiago_arc.toml), {span:g} s, {len(result.motion.t)} samples, mobman simulate:")
    for rtol in (1e-6, 1e-10):
        cost = []
        for track in (None, (400.0, 40.0)):
            start = time.perf_counter()
            done = replay(file, SimulationOptions(rtol=rtol, atol=rtol / 100), track)
            wall = time.perf_counter() - start
            value, name, at = done.largest_deviation()
            what = "open loop      " if track is None else "--track 400 40 "
            cost.append((wall, wall / done.simulation.evaluations))
            print(
                f"  {what} rtol {rtol:g}: {span / wall:6.3f} simulated s per wall-clock s ({wall:5.2f} s, "
                f"{done.simulation.evaluations:6d} evaluations, {1e3 * cost[-1][1]:.2f} ms "
                f"each), largest deviation {value:.2g} in {name} at t={at:.2f} s"
            )
        print(f"  tracked / open loop at rtol {rtol:g}: {cost[1][0] / cost[0][0]:.2f}x the wall-clock time, "
              f"{cost[1][1] / cost[0][1]:.2f}x per evaluation")  # fmt: skip


if __name__ == "__main__":
    main()
