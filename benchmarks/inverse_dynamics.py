"""Constrained inverse dynamics throughput, against a bare Pinocchio RNEA loop over the same states.

    python benchmarks/inverse_dynamics.py [--states 100000] [--repeats 3]

For each case, on the same random states (seeded), prints microseconds per
state and the ratio to the baseline, the bare Python loop
``pinocchio.rnea(model, data, q, v, a)`` over those states:

- formulation (a): the paper robot's five coordinates, Eq. (14) solved with
  A(q) of Eq. (11) and E(q) (:func:`constraints.inverse`);
- formulation (b): wheels as joints, on TIAGo (``tiago_no_hand``) and on the
  paper robot with 3 kg wheels: rolling rows from the wheel geometry
  (:class:`constraints.PlanarRollingConstraint`), and for reference from the
  wheel Jacobians state by state (:class:`constraints.RollingWheelConstraint`,
  on a tenth of the states);
- Pinocchio's batched ``rneaInParallel`` on one thread (what the solves use);
- the whole ``mobman.torques`` call over a sampled motion of as many states
  (wheel states, Eq. (11) residual and end-effector positions included).

Goals (issue 11): (a) at most 1.0x the bare loop, (b) at most 1.5x.

Then the whole ``torques()`` call on TIAGo over a sampled motion of ``--motion-states`` states
(4,001 by default), against the bare loop over the same full states, broken down into its parts,
each timed alone: the input checks, the wheel states (rates, accelerations, angles), the full-model
states, the solve (blocks of ``constraints.inverse.BLOCK_STATES``), the sideways force, the Eq. (11)
residual, the end-effector positions, the joint friction and couplings and the finiteness check. Timed
alone, a part reuses memory that, inside the call, is fresh (its page faults are the difference).
Goal (issue 23): at most 1.5x the bare loop.

Everything runs on one thread, like the bare loop: OpenBLAS is limited to one
thread (``OPENBLAS_NUM_THREADS=1`` unless set otherwise), and each candidate is
timed alternately with its baseline (best of the repeats, in CPU time of this
process), so that load from other processes hits both alike.
"""

# ruff: noqa: E402  (the thread limit must be set before NumPy loads)
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from constraints import JointActuation, PlanarRollingConstraint, RollingWheelConstraint, inverse_dynamics
from mobman import load_robot, sample_motion, soft_motion, torques
from mobman.dynamics.inverse import paper_formulation
from mobman.motion import Motion
from mobman.robot.paper_parameters import PaperParameters
from mobman.robot.robot import ROOT_JOINT, Robot
from mobman.trajectories import Unicycle

GOAL_A = 1.0
GOAL_B = 1.5
GOAL_TORQUES = 1.5
WHEEL_MASS = 3.0  # [kg]
Row = tuple[str, int, float, float]  # label, states, seconds, the baseline's seconds


def timed(repeats: int, candidate: Callable[[], object], baseline: Callable[[], object]) -> tuple[float, float]:
    """Best-of-repeats CPU times of ``candidate`` and ``baseline`` [s], run alternately.

    CPU time of this process (``time.process_time``), not wall-clock time: everything runs on one
    thread, so the two agree on an idle machine, and on a loaded one (other processes taking the
    cores) the wall-clock time of a call counts the time it waited for a core, by chance.
    """
    best_c = best_b = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        candidate()
        mid = time.process_time()
        baseline()
        best_c, best_b = min(best_c, mid - start), min(best_b, time.process_time() - mid)
    return best_c, best_b


def bare_loop(model: pin.Model, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> Callable[[], None]:
    data = model.createData()

    def run() -> None:
        for i in range(len(q)):
            pin.rnea(model, data, q[i], v[i], a[i])

    return run


def full_states(robot: Robot, n: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """Random states of the full model (wheel joints as (cos, sin)), from random reduced and wheel states."""
    nr = robot.reduced_model.nv
    q, v, a = rng.uniform(-3, 3, (n, nr)), rng.uniform(-2, 2, (n, nr)), rng.uniform(-5, 5, (n, nr))
    angle, rate, acc = rng.uniform(-3, 3, (n, 2)), rng.uniform(-5, 5, (n, 2)), rng.uniform(-9, 9, (n, 2))
    return robot.full_state(q, v, a, angle, rate, acc)


def arc_motion(robot: Robot, n: int) -> Motion:
    """A sampled motion of n states: an arc of the platform with every arm joint moving."""
    k = len(robot.arm_joints)
    arm = soft_motion(np.zeros(k), np.linspace(0.05, 0.4, k), jmax=2.0, amax=1.0, vmax=0.5)
    platform = Unicycle([0.0, 0.3, -0.05], [0.0, 0.2], robot.reference_offset, (0.0, 3.0))
    return sample_motion(platform, arm, np.linspace(0.0, 3.0, n))


def formulation_a(n: int, rep: int, rng: np.random.Generator) -> tuple[list[Row], float]:
    robot = load_robot()
    model = robot.reduced_model
    q, v, a = rng.uniform(-3, 3, (n, model.nq)), rng.uniform(-2, 2, (n, model.nv)), rng.uniform(-5, 5, (n, model.nv))
    constraint, actuation = paper_formulation(robot)
    pool = pin.ModelPool(model, 1)
    loop = bare_loop(model, q, v, a)
    t_a, base = timed(rep, lambda: inverse_dynamics(model, constraint, actuation, q, v, a), loop)
    t_par, base_par = timed(rep, lambda: pin.rneaInParallel(1, pool, q.T, v.T, a.T), loop)
    motion = arc_motion(robot, n)
    t_m, base_m = timed(rep, lambda: torques(robot, motion), bare_loop(model, motion.q, motion.q_dot, motion.q_ddot))
    rows = [
        (f"paper robot ({model.nv} velocities): bare pin.rnea loop", n, base, base),
        ("  pin.rneaInParallel, 1 thread", n, t_par, base_par),
        ("  (a) Eq. (14) constrained solve", n, t_a, base),
        ("  torques() over a motion, (a) + EE positions", n, t_m, base_m),
    ]
    return rows, t_a / base


def formulation_b(label: str, robot: Robot, n: int, rep: int, rng: np.random.Generator) -> tuple[list[Row], float]:
    model = robot.model
    nj = max(n // 10, 1)
    q, v, a = full_states(robot, n, rng)
    geometric = PlanarRollingConstraint.from_model(model, ROOT_JOINT, robot.wheels)
    jacobian = RollingWheelConstraint(model, robot.wheels)
    joints = JointActuation(model, robot.actuators)
    t_b, base = timed(rep, lambda: inverse_dynamics(model, geometric, joints, q, v, a), bare_loop(model, q, v, a))
    t_j, base_j = timed(
        rep,
        lambda: inverse_dynamics(model, jacobian, joints, q[:nj], v[:nj], a[:nj]),
        bare_loop(model, q[:nj], v[:nj], a[:nj]),
    )
    motion = arc_motion(robot, n)
    zeros = np.zeros((n, 2))
    fq, fv, fa = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, zeros, zeros, zeros)
    t_m, base_m = timed(rep, lambda: torques(robot, motion), bare_loop(model, fq, fv, fa))
    rows = [
        (f"{label} ({model.nv} velocities): bare pin.rnea loop", n, base, base),
        ("  (b) rolling rows from the wheel geometry", n, t_b, base),
        ("  (b) rolling rows from wheel Jacobians", nj, t_j, base_j),
        ("  torques() over a motion, (b) + EE positions", n, t_m, base_m),
    ]
    return rows, t_b / base


def torques_breakdown(n: int, rep: int) -> tuple[list[tuple[str, float]], float]:
    """(part, seconds) of one ``torques()`` call on TIAGo over n states, and the bare loop's seconds.

    The parts are the steps of formulation (b) (``mobman.dynamics.inverse._formulation_b``), each timed alone.
    """
    from mobman.dynamics import inverse as dyn

    robot = load_robot("tiago_no_hand")
    motion = arc_motion(robot, n)
    rate, acc, angle = wheels = dyn._wheels(robot, motion)
    q, v, a = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, angle, rate, acc)
    constraint = robot.planar_wheel_rows
    assert constraint is not None
    actuation = JointActuation(robot.model, (robot.wheels[0].joint, robot.wheels[1].joint, *robot.driven_joints))
    sol = inverse_dynamics(robot.model, constraint, actuation, q, v, a)
    result = torques(robot, motion)
    phi = motion.q[:, 2]
    c, s = np.cos(phi), np.sin(phi)

    def sideways() -> object:
        return -sum(sol.lam[:, 2 * i] * -s + sol.lam[:, 2 * i + 1] * c for i in range(len(robot.wheels)))

    qd = motion.q_dot
    parts: list[tuple[str, Callable[[], object]]] = [
        ("input checks (times, wheel inertia)", lambda: (dyn._check_times(motion), dyn.wheels_have_inertia(robot))),
        ("wheel states (rates, accelerations, angles)", lambda: dyn._wheels(robot, motion)),
        ("full-model states", lambda: robot.full_state(motion.q, motion.q_dot, motion.q_ddot, angle, rate, acc)),
        ("the solve (constraints.inverse_dynamics)", lambda: dyn._wheel_solve(robot, q, v, a)),
        ("sideways force (with cos, sin of the heading)", lambda: (np.cos(phi), np.sin(phi), sideways())),
        ("Eq. (11) residual", lambda: qd[:, 0] * s - qd[:, 1] * c + robot.reference_offset * qd[:, 2]),
        ("end-effector positions", lambda: robot.full_end_effector_chain.positions(q)),
        ("joint friction and couplings (transmission)",
         lambda: dyn.transmission(robot, sol.tau, np.hstack([rate, robot.driven_rates(qd)]))),
        ("finiteness check", lambda: dyn._check_finite(result)),
    ]  # fmt: skip
    loop = bare_loop(robot.model, q, v, a)
    whole, base = timed(rep, lambda: torques(robot, motion), loop)
    assert wheels is not None
    rows = [("torques() (TIAGo, formulation (b))", whole)]
    for label, part in parts:
        rows.append((f"  {label}", timed(rep, part, lambda: None)[0]))
    return rows, base


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--motion-states", type=int, default=4001)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} (1 min) on {os.cpu_count()} cores")
    n, rep = args.states, args.repeats
    rng = np.random.default_rng(0)
    rows, ratio_a = formulation_a(n, rep, rng)
    goals = [("(a) paper robot", ratio_a, GOAL_A)]
    for label, robot in (
        ("TIAGo (tiago_no_hand)", load_robot("tiago_no_hand")),
        (f"paper robot, {WHEEL_MASS:g} kg wheels", load_robot(params=PaperParameters(wheel_mass=WHEEL_MASS))),
    ):
        more, ratio = formulation_b(label, robot, n, rep, rng)
        rows += more
        goals.append((f"(b) {label}", ratio, GOAL_B))
    threads = os.environ["OPENBLAS_NUM_THREADS"]
    print(f"{n} random states per case, best of {rep}, OPENBLAS_NUM_THREADS={threads}")
    print(f"{'':52} {'states':>7} {'us/state':>9} {'x loop':>7}")
    for label, count, t, baseline in rows:
        print(f"{label:52} {count:>7} {t / count * 1e6:>9.2f} {t / baseline:>7.2f}")
    m = args.motion_states
    parts, base = torques_breakdown(m, max(rep, 5))
    print(f"torques() over a sampled motion of {m} states, best of {max(rep, 5)}; "
          f"bare loop {base / m * 1e6:.2f} us/state")  # fmt: skip
    for label, t in parts:
        print(f"{label:52} {m:>7} {t / m * 1e6:>9.2f} {t / base:>7.2f}")
    beyond = parts[0][1] - parts[4][1]  # the whole call less the solve
    label = "  beyond the solve (the whole call less the solve)"
    print(f"{label:52} {m:>7} {beyond / m * 1e6:>9.2f} {beyond / base:>7.2f}")
    goals.append(("torques() on TIAGo, 4,001 states" if m == 4001 else f"torques() on TIAGo, {m} states",
                  parts[0][1] / base, GOAL_TORQUES))  # fmt: skip
    for label, ratio, goal in goals:
        verdict = "met" if ratio <= goal else "NOT met"
        print(f"goal: {label}: at most {goal:.1f}x the bare loop -> {ratio:.2f}x, {verdict}")


if __name__ == "__main__":
    main()
