"""Inverse dynamics throughput of the paper robot, against a bare Pinocchio RNEA loop.

    python benchmarks/inverse_dynamics.py [--states 100000]

Prints states per second for:
- the bare loop ``pinocchio.rnea(model, data, q, v, a)`` over the states (baseline);
- formulation (a): the full constrained solve of Eq. (14) (RNEA + A(q), S(q),
  E(q), tau and lambda), as :func:`constraints.inverse_dynamics` runs it;
- formulation (b): wheels as coordinates, constraint rows from the wheel
  Jacobians (one Jacobian computation per state).
and each one's cost relative to the baseline. Goal for (a): at most 2x.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from constraints import JointActuation, RollingWheelConstraint, inverse_dynamics
from mobman import load_robot
from mobman.dynamics import paper_formulation


def best_of(repeats: int, fn) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    n = args.states
    robot = load_robot()
    model = robot.reduced_model
    data = model.createData()
    rng = np.random.default_rng(0)
    q = rng.uniform(-3, 3, (n, model.nq))
    v = rng.uniform(-2, 2, (n, model.nv))
    a = rng.uniform(-5, 5, (n, model.nv))
    constraint, actuation = paper_formulation(robot)

    def bare() -> None:
        for i in range(n):
            pin.rnea(model, data, q[i], v[i], a[i])

    def full_a() -> None:
        inverse_dynamics(model, constraint, actuation, q, v, a, data)

    # Formulation (b) on a tenth of the states: it loops over Jacobians per state.
    nb = max(n // 10, 1)
    full_model = robot.model
    qf = np.array(
        [
            pin.randomConfiguration(full_model, -3 * np.ones(full_model.nq), 3 * np.ones(full_model.nq))
            for _ in range(nb)
        ]
    )
    vf = rng.uniform(-2, 2, (nb, full_model.nv))
    af = rng.uniform(-5, 5, (nb, full_model.nv))
    wheels = RollingWheelConstraint(full_model, robot.wheels)
    joints = JointActuation(full_model, robot.actuators)
    fdata = full_model.createData()

    def bare_b() -> None:
        for i in range(nb):
            pin.rnea(full_model, fdata, qf[i], vf[i], af[i])

    def full_b() -> None:
        inverse_dynamics(full_model, wheels, joints, qf, vf, af, fdata)

    t_bare = best_of(args.repeats, bare)
    t_a = best_of(args.repeats, full_a)
    t_bare_b = best_of(args.repeats, bare_b)
    t_b = best_of(args.repeats, full_b)
    print(f"paper robot, {n} random states (best of {args.repeats})")
    print(f"{'':44} {'states/s':>12} {'us/state':>9} {'x RNEA':>7}")
    for label, count, t, base in (
        ("bare pinocchio.rnea loop (5 coordinates)", n, t_bare, t_bare),
        ("(a) Eq. (14) full constrained solve", n, t_a, t_bare),
        (f"bare pinocchio.rnea loop (7 coords, {nb})", nb, t_bare_b, t_bare_b),
        (f"(b) wheel-Jacobian constraints ({nb})", nb, t_b, t_bare_b),
    ):
        print(f"{label:44} {count / t:>12,.0f} {t / count * 1e6:>9.2f} {t / base:>7.2f}")
    ratio = t_a / t_bare
    print(f"goal: (a) at most 2x the bare RNEA loop -> {ratio:.2f}x: {'met' if ratio <= 2.0 else 'NOT met'}")


if __name__ == "__main__":
    main()
