"""Forward simulation under the no-slip constraint: apply torques, see where the robot goes.

The robot's full model (wheel joints included, so wheel inertia counts) is
integrated in reduced velocities: v = S(q) nu, where nu are the actuated
joints' velocities (wheel rates, arm rates) and S(q) is the partitioned
null-space basis of the rolling constraints (smooth in q). The no-slip
constraint then holds by construction at every instant; positions follow
by ``pin.integrate`` from the accumulated tangent displacement. scipy's
``solve_ivp`` (DOP853 by default) integrates with the tolerances given.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from constraints import JointActuation, RollingWheelConstraint, partitioned_basis, reduced_forward_dynamics
from mobman.errors import MobmanError
from mobman.motion import check_times
from mobman.robot import Robot

Arr = NDArray[np.float64]
TorqueInput = Callable[[float], Arr]
"""tau(t) [N m], one value per actuator in ``robot.actuators`` order."""


@dataclass(frozen=True)
class SimulationOptions:
    """rtol, atol: solve_ivp tolerances; method: its integrator; saturate: clip at the URDF effort limits."""

    rtol: float = 1e-10
    atol: float = 1e-12
    method: str = "DOP853"
    saturate: bool = False
    progress: bool | None = None  # None: a progress bar only on a terminal


@dataclass(frozen=True)
class Simulation:
    """The simulated motion at the requested times.

    Attributes:
        t: (N,) [s]. q, q_dot, q_ddot: (N, 3 + n_arm) in the paper's coordinates
        (x, y, phi of base_link, then the arm joints). wheel_angle, wheel_rate: (N, 2).
        tau: (N, m) the torques applied (after saturation) [N m].
        residual: (N,) largest |A(q) v| of the rolling rows [m/s].
        kinetic_energy: (N,) [J].
    """

    t: Arr
    q: Arr
    q_dot: Arr
    q_ddot: Arr
    wheel_angle: Arr
    wheel_rate: Arr
    tau: Arr
    residual: Arr
    kinetic_energy: Arr


class _Progress:
    def __init__(self, total: float, enabled: bool | None) -> None:
        self.bar = None
        if enabled is None:
            enabled = sys.stderr.isatty()
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="s", desc="simulating", leave=False, file=sys.stderr)
        self.done = 0.0

    def update(self, t: float) -> None:
        if self.bar is not None and t > self.done:
            self.bar.update(t - self.done)
            self.done = t

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def simulate(
    robot: Robot,
    torque: TorqueInput,
    t: Arr,
    q0: Arr,
    nu0: Arr,
    wheel_angle0: Arr | None = None,
    options: SimulationOptions = SimulationOptions(),  # noqa: B008 (frozen)
) -> Simulation:
    """Integrate the constrained dynamics from (q0, nu0) under ``torque`` and sample at times ``t``.

    Args:
        q0: initial paper coordinates (3 + n_arm,) [m, m, rad, rad...].
        nu0: initial actuated velocities (wheel rates, arm rates) [rad/s].
        wheel_angle0: initial wheel angles [rad] (zeros by default).
    """
    t = check_times(t)
    model, data = robot.model, robot.model.createData()
    constraint = RollingWheelConstraint(model, robot.wheels)
    e = JointActuation(model, robot.actuators).matrix(np.zeros(model.nq))
    independent = np.array([model.joints[model.getJointId(n)].idx_v for n in robot.actuators])
    limits = np.array([model.effortLimit[i] for i in independent])
    n_act = len(independent)
    q0 = np.asarray(q0, dtype=float)
    nu0 = np.asarray(nu0, dtype=float)
    if q0.shape != (3 + len(robot.arm_joints),) or nu0.shape != (n_act,):
        raise MobmanError(f"initial state must be q0 ({3 + len(robot.arm_joints)},) and nu0 ({n_act},)")
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(nu0))):
        raise MobmanError("initial state holds NaN or infinite values")
    angles0 = np.zeros(2) if wheel_angle0 is None else np.asarray(wheel_angle0, dtype=float)
    zeros = np.zeros((1, len(q0)))
    q_start = robot.full_state(q0[None], zeros, zeros, angles0[None], np.zeros((1, 2)), np.zeros((1, 2)))[0][0]

    def applied(time: float) -> Arr:
        tau = np.asarray(torque(time), dtype=float)
        if tau.shape != (n_act,) or not np.all(np.isfinite(tau)):
            raise MobmanError(f"torque input must give {n_act} finite values at t={time} s, got {tau}")
        return np.clip(tau, -limits, limits) if options.saturate else tau

    def state(y: Arr) -> tuple[Arr, Arr, Arr]:
        q = pin.integrate(model, q_start, y[: model.nv])
        s = partitioned_basis(constraint.matrix(q), independent)
        return q, s, s @ y[model.nv :]

    progress = _Progress(float(t[-1] - t[0]), options.progress)

    def rhs(time: float, y: Arr) -> Arr:
        q, s, v = state(y)
        _, a = reduced_forward_dynamics(model, data, constraint, s, q, v, e @ applied(time))
        progress.update(time - t[0])
        # nu are the independent velocities themselves, so their rates are those entries of a
        # (the reduced coordinate nu_dot differs from them by the particular solution a_p).
        return np.concatenate([v, a[independent]])

    y0 = np.concatenate([np.zeros(model.nv), nu0])
    try:
        sol = solve_ivp(rhs, (t[0], t[-1]), y0, method=options.method, t_eval=t, rtol=options.rtol,
                        atol=options.atol)  # fmt: skip
    finally:
        progress.close()
    if not sol.success:
        raise MobmanError(f"simulation failed at t={sol.t[-1] if sol.t.size else t[0]} s: {sol.message}")
    return _samples(robot, constraint, e, independent, q_start, sol.y.T, t, applied, data)


def _samples(robot, constraint, e, independent, q_start, ys, t, applied, data) -> Simulation:
    model = robot.model
    n = len(t)
    red = robot.reduced_model
    arm_full = [model.joints[model.getJointId(j)].idx_q for j in robot.arm_joints]
    arm_v = [model.joints[model.getJointId(j)].idx_v for j in robot.arm_joints]
    wheel_v = [model.joints[model.getJointId(w.joint)].idx_v for w in robot.wheels]
    q_out, qd_out, qdd_out = (np.empty((n, red.nq)) for _ in range(3))
    angle, rate, tau_out = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, len(independent)))
    residual, energy = np.empty(n), np.empty(n)
    for i, y in enumerate(ys):
        q = pin.integrate(model, q_start, y[: model.nv])
        s = partitioned_basis(constraint.matrix(q), independent)
        v = s @ y[model.nv :]
        tau = applied(float(t[i]))
        _, a = reduced_forward_dynamics(model, data, constraint, s, q, v, e @ tau)
        q_out[i] = np.concatenate([q[:3], q[arm_full]])
        qd_out[i] = np.concatenate([v[:3], v[arm_v]])
        qdd_out[i] = np.concatenate([a[:3], a[arm_v]])
        angle[i] = y[wheel_v]
        rate[i] = v[wheel_v]
        tau_out[i] = tau
        residual[i] = np.max(np.abs(constraint.matrix(q) @ v))
        energy[i] = pin.computeKineticEnergy(model, data, q, v)
    return Simulation(t, q_out, qd_out, qdd_out, angle, rate, tau_out, residual, energy)


SIMULATE_COLUMNS = ("t", "x_F", "y_F", "phi", "theta_1", "theta_2", "theta_l_dot", "theta_r_dot", "theta_1_dot",
                    "theta_2_dot", "tau_l", "tau_r", "tau_1", "tau_2")  # fmt: skip
"""Columns a result file needs for :func:`replay`."""


def replay(robot: Robot, columns: dict[str, Arr], options: SimulationOptions, source: str = "result") -> Simulation:
    """Simulate the torque columns of a result file from its first state, on its time grid.

    Between samples the torques are interpolated by a cubic spline
    (scipy's not-a-knot ``CubicSpline``): exact for polynomial torques of
    degree <= 3 and O(dt^4) for smooth ones; at a kink (a soft-motion
    profile switching segments) the spline rounds the corner over one step.
    """
    from scipy.interpolate import CubicSpline

    missing = [c for c in SIMULATE_COLUMNS if c not in columns]
    if missing:
        raise MobmanError(f"{source} lacks the column(s) {', '.join(missing)}")
    t = check_times(columns["t"])
    for name in SIMULATE_COLUMNS:
        bad = np.flatnonzero(~np.isfinite(columns[name]))
        if bad.size:
            raise MobmanError(f"{source}: {name} is not finite at t={t[bad[0]]} s")
    tau = np.column_stack([columns[c] for c in ("tau_l", "tau_r", "tau_1", "tau_2")])
    spline = CubicSpline(t, tau, axis=0) if len(t) >= 4 else None

    def torque(time: float) -> Arr:
        if spline is None:
            return np.array([np.interp(time, t, tau[:, k]) for k in range(tau.shape[1])])
        return spline(np.clip(time, t[0], t[-1]))

    q0 = np.array([columns[c][0] for c in ("x_F", "y_F", "phi", "theta_1", "theta_2")])
    nu0 = np.array([columns[c][0] for c in ("theta_l_dot", "theta_r_dot", "theta_1_dot", "theta_2_dot")])
    angles0 = np.array([columns.get("theta_l", np.zeros(1))[0], columns.get("theta_r", np.zeros(1))[0]])
    return simulate(robot, torque, t, q0, nu0, angles0, options)


def simulation_columns(robot: Robot, sim: Simulation, planned: dict[str, Arr]) -> dict[str, Arr]:
    """The simulated motion in the result-file column format, plus deviations from ``planned``."""
    from mobman.dynamics import end_effector_positions

    names = ("x_F", "y_F", "phi", "theta_1", "theta_2")
    cols: dict[str, Arr] = {"t": sim.t}
    for i, name in enumerate(names):
        cols[name], cols[f"{name}_dot"], cols[f"{name}_ddot"] = sim.q[:, i], sim.q_dot[:, i], sim.q_ddot[:, i]
    cols["theta_l_dot"], cols["theta_r_dot"] = sim.wheel_rate.T
    for k, name in enumerate(("tau_l", "tau_r", "tau_1", "tau_2")):
        cols[name] = sim.tau[:, k]
    phi, qd = sim.q[:, 2], sim.q_dot
    cols["residual"] = qd[:, 0] * np.sin(phi) - qd[:, 1] * np.cos(phi) + robot.reference_offset * qd[:, 2]
    cols["x_E"], cols["y_E"], cols["z_E"] = end_effector_positions(robot, sim.q).T
    cols["theta_l"], cols["theta_r"] = sim.wheel_angle.T
    cols["wheel_residual"] = sim.residual
    cols["kinetic_energy"] = sim.kinetic_energy
    for name in names:
        cols[f"dev_{name}"] = sim.q[:, names.index(name)] - planned[name]
    return cols
