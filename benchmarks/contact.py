"""Cost of the contact analysis (ZMP, tip-over margin, loads, friction usage) against a bare Pinocchio loop.

    python benchmarks/contact.py [--samples 20000]

For the paper robot and TIAGo (without its hand) over the same motion, prints
microseconds per sample for:
- the bare loop ``pinocchio.computeCentroidalMomentumTimeVariation`` (baseline);
- :func:`mobman.analysis.contact.analyse_contact` (the ground wrench, one RNEA per sample
  for the wheels' spin, then NumPy over all samples);
- :func:`mobman.dynamics.inverse.torques` of the same motion, for scale;
and the analysis's cost relative to the baseline and to the torques.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from mobman import load_robot, sample_motion, soft_motion
from mobman.analysis.contact import analyse_contact, contact_geometry
from mobman.dynamics.inverse import torques
from mobman.trajectories import Unicycle


def best_of(repeats: int, fn) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def measure(name: str | None, n: int, repeats: int) -> None:
    """Print one row: the robot's name, n samples, the three timings and the two ratios."""
    robot = load_robot(name) if name else load_robot()
    n_arm = len(robot.arm_joints)
    t = np.linspace(0.0, 3.0, n)
    arm = soft_motion(np.zeros(n_arm), np.linspace(0.05, 0.4, n_arm), jmax=2.0, amax=1.0, vmax=0.5)
    platform = Unicycle([0.0, 0.3, -0.05], [0.0, 0.2], robot.reference_offset, (0.0, 3.0))
    result = torques(robot, sample_motion(platform, arm, t))
    m = result.motion
    q, v, a = robot.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
    model, data = robot.model, robot.model.createData()
    geometry = contact_geometry(robot)

    def loop() -> None:
        for i in range(n):
            pin.computeCentroidalMomentumTimeVariation(model, data, q[i], v[i], a[i])

    base = best_of(repeats, loop)
    contact = best_of(repeats, lambda: analyse_contact(robot, result, geometry=geometry))
    dyn = best_of(repeats, lambda: torques(robot, m))
    us = 1e6 / n
    print(f"{robot.name[:14]:<14} {n:>8} {base * us:>13.2f} us {contact * us:>13.2f} us {dyn * us:>7.2f} us "
          f"{contact / base:>6.2f}x {contact / dyn:>8.2f}x")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"{'robot':<14} {'samples':>8} {'centroidal loop':>16} {'analyse_contact':>16} {'torques':>10} "
          f"{'x loop':>7} {'x torques':>9}")  # fmt: skip
    measure(None, args.samples, args.repeats)
    measure("tiago_no_hand", args.samples // 4, args.repeats)


if __name__ == "__main__":
    main()
