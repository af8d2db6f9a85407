"""Forward simulation under the no-slip constraint: apply torques, see where the robot goes.

The robot's full model (wheel joints included, so wheel inertia counts) is
integrated in reduced velocities: v = S(q) nu, where nu are the actuated
joints' velocities (wheel rates, arm rates) and S(q) is the partitioned
null-space basis of the rolling constraints (smooth in q). The no-slip
constraint then holds by construction at every instant. scipy's
``solve_ivp`` (DOP853 by default, LSODA when joint friction acts: :func:`integrator`)
integrates with the tolerances given.

Positions: the state holds the accumulated tangent displacement
delta = integral of v dt, and q = ``pin.integrate(model, q0, delta)``. That
is exact only when every joint's configuration space is a commutative group,
R^n or SO(2): true of every mobman robot (the planar root is PX + PY + RZ,
arm joints are 1-DoF revolute, prismatic or continuous, wheels continuous joints),
and every joint's angle is its start plus its accumulated displacement (no
wrapping for continuous joints). Followers of couplings move with their
leaders (v = S C nu, Eq. (T1)), and each joint's URDF damping and friction act
against its rate (:func:`mobman.robot.pinocchio_model.dissipative_efforts`, unless the
robot was loaded with ``joint_friction=False``), as in :func:`mobman.dynamics.torques`. A
model with any other joint (planar SE(2), spherical, free-flyer) is refused
with a :class:`SimulationError` rather than integrated wrongly.

The work is bounded: at most ``max_evaluations`` right-hand-side evaluations
and ``max_seconds`` of wall-clock time, or a :class:`SimulationError` naming
the figure and how to raise it; a run whose pace projects more than
:data:`PROJECTION_FACTOR` times its evaluation budget stops early, without
spending the whole budget first.
"""

from __future__ import annotations

import sys
import time as clock
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import (
    ConstraintError,
    CoupledActuation,
    RollingWheelConstraint,
    coupled_basis,
    partitioned_basis,
    reduced_forward_dynamics,
)
from mobman.errors import SimulationError
from mobman.motion import check_times
from mobman.robot.pinocchio_model import dissipative_efforts
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]
TorqueInput = Callable[[float], Arr]
"""tau(t) [N m or N], one value per actuator in ``robot.actuators`` order."""
Feedback = Callable[[float, Arr, Arr], Arr]
"""effort(t, positions, rates) [N m or N] per actuator; positions are the wheel angles then the arm joints."""

METHODS = ("auto", "RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
MIN_RTOL = 100 * np.finfo(float).eps
"""The smallest relative tolerance solve_ivp honours (it silently raises smaller ones to this)."""


@dataclass(frozen=True)
class SimulationOptions:
    """How to integrate.

    Attributes:
        rtol, atol: solve_ivp tolerances (rtol >= :data:`MIN_RTOL`).
        method: its integrator (one of :data:`METHODS`); "auto": DOP853, or LSODA (which switches to a stiff
            method) when joint damping or friction acts: the friction's slope f / V_EPS on a light joint
            (TIAGo's wrist) makes the dynamics too stiff for an explicit method.
        saturate: clip the applied efforts at their effort limits (:func:`effort_limits`: the URDF's, or a
            scenario's ``[limits]``).
        progress: a progress bar on stderr; None: only on a terminal.
        max_evaluations: right-hand-side evaluations allowed (CLI ``--max-evaluations``).
        max_seconds: wall-clock budget [s] (CLI ``--max-seconds``).
    """

    rtol: float = 1e-10
    atol: float = 1e-12
    method: str = "auto"
    saturate: bool = False
    progress: bool | None = None
    max_evaluations: int = 200_000
    max_seconds: float = 120.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.rtol) and MIN_RTOL <= self.rtol < 1):
            raise SimulationError(
                f"rtol={self.rtol:g} is outside [{MIN_RTOL:.3g}, 1): the integrator cannot honour a relative "
                "tolerance below 100 machine epsilons"
            )
        if not (np.isfinite(self.atol) and self.atol > 0):
            raise SimulationError(f"atol={self.atol:g} must be positive and finite")
        if self.method not in METHODS:
            raise SimulationError(f"method {self.method!r} is not one of {', '.join(METHODS)}")
        if not (isinstance(self.max_evaluations, int) and self.max_evaluations > 0):
            raise SimulationError(f"max_evaluations={self.max_evaluations!r} must be a positive whole number")
        if not (np.isfinite(self.max_seconds) and self.max_seconds > 0):
            raise SimulationError(f"max_seconds={self.max_seconds!r} must be positive and finite")


@dataclass(frozen=True)
class Simulation:
    """The simulated motion at the requested times.

    Attributes:
        t: (N,) [s]. q, q_dot, q_ddot: (N, 3 + n_arm) in the result-file coordinates
            (x, y, phi of the root link, then the arm joints) [m, rad; per joint type].
        wheel_angle, wheel_rate: (N, 2) [rad, rad/s], starting at the given initial angles.
        tau: (N, m) the efforts applied (after saturation) [N m or N].
        tau_command: (N, m) the efforts asked for: feed-forward plus feedback, before saturation.
        tau_feedback: (N, m) the feedback part of ``tau_command`` (zero without feedback).
        positions: (N, m) actuator positions: wheel angles, then arm joints [rad or m].
        residual: (N,) largest |A(q) v| of the rolling rows [m/s].
        kinetic_energy: (N,) [J].
        evaluations: right-hand-side evaluations the integration took.
    """

    t: Arr
    q: Arr
    q_dot: Arr
    q_ddot: Arr
    wheel_angle: Arr
    wheel_rate: Arr
    tau: Arr
    tau_command: Arr
    tau_feedback: Arr
    positions: Arr
    residual: Arr
    kinetic_energy: Arr
    evaluations: int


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


class _Stop(Exception):
    """Raised inside the right-hand side to end an integration: the message, the option and its limit."""

    def __init__(self, message: str, option: str | None = None, limit: float | None = None) -> None:
        super().__init__(message)
        self.option, self.limit = option, limit


PROJECTION_FACTOR = 10
"""An integration whose pace so far projects more than this many times its evaluation budget stops early."""


class _Budget:
    """Counts right-hand-side evaluations and wall-clock time against the options' limits."""

    def __init__(self, options: SimulationOptions, t0: float, span: float) -> None:
        self.options, self.t0, self.span = options, t0, span
        self.count, self.reached = 0, t0
        self.started = clock.perf_counter()

    def spend(self, time: float) -> None:
        """One evaluation at ``time`` [s]; raises :class:`_Stop` when a limit is reached."""
        self.count += 1
        self.reached = max(self.reached, time)
        limit = self.options.max_evaluations
        option = "(raise it with --max-evaluations or SimulationOptions.max_evaluations)"
        if self.count > limit:
            raise _Stop(f"stopped after {limit} right-hand-side evaluations, the limit {option}", "max_evaluations",
                        limit)  # fmt: skip
        if self.count % 64:
            return
        seconds = self.options.max_seconds
        if clock.perf_counter() - self.started > seconds:
            raise _Stop(f"stopped after {seconds:g} s of wall-clock time, the limit (raise it with --max-seconds "
                        "or SimulationOptions.max_seconds)", "max_seconds", seconds)  # fmt: skip
        # Judged once a twentieth of the budget (at least 1000 evaluations) is spent, so that a slow
        # start (a transient) does not end a run that would finish.
        if self.count >= max(1000, limit // 20):
            projected = self.count * self.span / max(self.reached - self.t0, self.span * 1e-12)
            if projected > PROJECTION_FACTOR * limit:
                raise _Stop(f"stopped after {self.count} right-hand-side evaluations: at its pace so far it would "
                            f"need about {projected:.2g}, more than {PROJECTION_FACTOR} times the limit of {limit} "
                            f"{option}", "max_evaluations", limit)  # fmt: skip


def check_commutative(model: pin.Model) -> None:
    """Refuse a model whose positions cannot be rebuilt from accumulated tangent displacements."""
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        if not (joint.nq == joint.nv or (joint.nq == 2 and joint.nv == 1)):
            raise SimulationError(
                f"joint {model.names[jid]!r} ({joint.shortname()}) is neither R^n nor SO(2): the simulator "
                "rebuilds positions from accumulated tangent displacements, exact only for those"
            )


class Efforts:
    """The efforts a right-hand side applies: feed-forward ``torque`` plus ``feedback``, clipped when saturating.

    Subclasses set ``torque``, ``feedback``, ``options``, ``limits`` (per actuator) and ``n`` (actuators).
    """

    torque: TorqueInput
    feedback: Feedback | None
    options: SimulationOptions
    limits: Arr
    n: int

    def efforts(self, time: float, positions: Arr, rates: Arr) -> tuple[Arr, Arr, Arr]:
        """(applied, commanded, feedback) efforts at ``time``."""
        tau = np.asarray(self.torque(time), dtype=float)
        if tau.shape != (self.n,) or not np.all(np.isfinite(tau)):
            raise SimulationError(f"torque input must give {self.n} finite values at t={time} s, got {tau}")
        fb = np.zeros(self.n) if self.feedback is None else np.asarray(self.feedback(time, positions, rates))
        command = tau + fb
        applied = np.clip(command, -self.limits, self.limits) if self.options.saturate else command
        return applied, command, fb


class _Dynamics(Efforts):
    """The right-hand side and the quantities derived from a state y = [delta (nv), nu (m)]."""

    def __init__(self, robot: Robot, q_start: Arr, angles0: Arr, arm0: Arr, torque: TorqueInput,
                 feedback: Feedback | None, options: SimulationOptions) -> None:  # fmt: skip
        model = robot.model
        self.robot, self.model, self.data = robot, model, model.createData()
        self.constraint = RollingWheelConstraint(model, robot.wheels)
        joints = (robot.wheels[0].joint, robot.wheels[1].joint, *robot.driven_joints)
        self.coupling = robot.coupling_matrix()
        self.e = CoupledActuation(model, joints, robot.actuators, self.coupling).matrix(np.zeros(model.nq))
        self.joint_v = np.array([model.joints[model.getJointId(n)].idx_v for n in joints])
        self.independent = np.array([model.joints[model.getJointId(n)].idx_v for n in robot.actuators])
        self.damping, self.friction = robot.dissipation()
        self.limits = effort_limits(robot)
        self.arm_v = np.array([model.joints[model.getJointId(j)].idx_v for j in robot.arm_joints], dtype=int)
        self.wheel_v = np.array([model.joints[model.getJointId(w.joint)].idx_v for w in robot.wheels])
        self.q_start, self.angles0, self.arm0 = q_start, angles0, arm0
        self.torque, self.feedback, self.options = torque, feedback, options
        self.n = len(self.independent)

    def evaluate(self, time: float, y: Arr) -> tuple[Arr, Arr, Arr, Arr, tuple[Arr, Arr, Arr]]:
        """q, v, a, actuator positions and the efforts at state y."""
        nv = self.model.nv
        q = pin.integrate(self.model, self.q_start, y[:nv])
        # nu are the actuators' velocities: the joints' follow by the couplings (v_joints = C nu, Eq. (T1))
        s = coupled_basis(partitioned_basis(self.constraint.matrix(q), self.joint_v), self.coupling)
        nu = y[nv:]
        v = s @ nu
        # every joint is R or SO(2): its angle is its start plus the accumulated displacement
        positions = np.concatenate([self.angles0 + y[self.wheel_v], self.arm0 + y[self.arm_v]])
        efforts = self.efforts(time, positions, nu)
        force = self.e @ efforts[0]
        force[self.joint_v] -= dissipative_efforts(self.damping, self.friction, v[self.joint_v])
        _, a = reduced_forward_dynamics(self.model, self.data, self.constraint, s, q, v, force)
        return q, v, a, positions, efforts


def simulate(
    robot: Robot,
    torque: TorqueInput,
    t: Arr,
    q0: Arr,
    nu0: Arr,
    wheel_angle0: Arr | None = None,
    options: SimulationOptions = SimulationOptions(),  # noqa: B008 (frozen)
    feedback: Feedback | None = None,
) -> Simulation:
    """Integrate the constrained dynamics from (q0, nu0) under ``torque`` (+ ``feedback``), sampled at ``t``.

    Args:
        torque: feed-forward efforts tau(t), one per actuator [N m or N].
        q0: initial coordinates (3 + n_arm,) [m, m, rad, then per joint type].
        nu0: initial actuated velocities (wheel rates, arm rates) [rad/s or m/s].
        wheel_angle0: initial wheel angles [rad] (zeros by default); the output's angles start there.
        feedback: an effort added to ``torque`` from the actuator state (see :data:`Feedback`).

    Raises:
        SimulationError: bad initial state or torque input, a failed integration, or a spent budget (then
            its attributes ``time`` [s], ``option`` ("max_evaluations" or "max_seconds") and ``limit``).
    """
    t = check_times(t)
    check_commutative(robot.model)
    n_arm, n_act = len(robot.arm_joints), len(robot.actuators)
    q0 = np.asarray(q0, dtype=float)
    nu0 = np.asarray(nu0, dtype=float)
    angles0 = np.zeros(2) if wheel_angle0 is None else np.asarray(wheel_angle0, dtype=float)
    if q0.shape != (3 + n_arm,) or nu0.shape != (n_act,) or angles0.shape != (2,):
        raise SimulationError(
            f"initial state must be q0 ({3 + n_arm},), nu0 ({n_act},) and wheel_angle0 (2,); got "
            f"{q0.shape}, {nu0.shape} and {angles0.shape}"
        )
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(nu0)) and np.all(np.isfinite(angles0))):
        raise SimulationError("initial state holds NaN or infinite values")
    zeros = np.zeros((1, len(q0)))
    q_start = robot.full_state(q0[None], zeros, zeros, angles0[None], np.zeros((1, 2)), np.zeros((1, 2)))[0][0]
    dyn = _Dynamics(robot, q_start, angles0, q0[3:], torque, feedback, options)
    model = robot.model
    # nu are the independent velocities themselves, so their rates are those entries of a
    # (the reduced coordinate nu_dot differs from them by the particular solution a_p).
    y0 = np.concatenate([np.zeros(model.nv), nu0])
    ys, count = integrate(dyn, dyn.independent, t, y0, integrator(robot, options), options)
    return samples(dyn, ys, t, count, dyn.arm_v, dyn.wheel_v)


class Evaluates(Protocol):
    """A right-hand side's dynamics: ``evaluate(time, y) -> (q, v, a, positions, efforts)``, its robot and model,
    the rolling constraint, and the arm's and base joints' starting positions (arm0, angles0)."""

    robot: Robot
    model: pin.Model
    data: pin.Data
    constraint: RollingWheelConstraint
    arm0: Arr
    angles0: Arr

    def evaluate(self, time: float, y: Arr) -> tuple[Arr, Arr, Arr, Arr, tuple[Arr, Arr, Arr]]: ...


def integrate(dyn: Evaluates, rates: NDArray[np.intp], t: Arr, y0: Arr, method: str,
              options: SimulationOptions) -> tuple[Arr, int]:  # fmt: skip
    """solve_ivp of y' = [v, a[rates]] (``dyn.evaluate``) from ``y0`` over t's span, sampled at ``t``: the states
    (len(t), len(y0)) and the right-hand-side evaluations it took, within ``options``' budget.

    A spent budget, a constraint that cannot be solved or a failed step is a :class:`SimulationError` (a spent
    budget's has the attributes ``time`` [s], ``option`` and ``limit``).
    """
    progress = _Progress(float(t[-1] - t[0]), options.progress)
    budget = _Budget(options, float(t[0]), float(t[-1] - t[0]))

    def rhs(time: float, y: Arr) -> Arr:
        budget.spend(time)
        if not np.all(np.isfinite(y)):
            raise _Stop("stopped: its state is no longer finite")
        _, v, a, _, _ = dyn.evaluate(time, y)
        progress.update(time - t[0])
        return np.concatenate([v, a[rates]])

    from scipy.integrate import solve_ivp

    try:
        with np.errstate(all="ignore"):  # overflow shows as a non-finite state or a failed step, reported below
            sol = solve_ivp(rhs, (t[0], t[-1]), y0, method=method, t_eval=t, rtol=options.rtol, atol=options.atol)
    except _Stop as stop:
        error = SimulationError(f"simulation {stop} at t={budget.reached:.6g} s of [{t[0]:g}, {t[-1]:g}] s: "
                                "the motion is stiff or diverging, or the span is long")  # fmt: skip
        vars(error).update(time=budget.reached, option=stop.option, limit=stop.limit)  # values for programs
        raise error from None
    except (ConstraintError, np.linalg.LinAlgError) as exc:
        raise SimulationError(f"simulation failed at t={budget.reached:.6g} s: {exc}") from exc
    finally:
        progress.close()
    ts = np.asarray(sol.t, dtype=float).ravel()
    if not sol.success or ts.size != t.size:
        at = ts[-1] if ts.size else budget.reached
        raise SimulationError(f"simulation failed at t={at:.6g} s: {sol.message}")
    return np.asarray(sol.y).T, budget.count


def samples(dyn: Evaluates, ys: Arr, t: Arr, evaluations: int, arm_v: NDArray[np.intp],
            base_v: NDArray[np.intp]) -> Simulation:  # fmt: skip
    """The :class:`Simulation` of states ``ys`` at ``t``: the arm's coordinates at the velocity indices ``arm_v``,
    the base joints' (wheels') at ``base_v``, each its start (``dyn.arm0``, ``dyn.angles0``) plus its displacement."""
    robot, model, data = dyn.robot, dyn.model, dyn.data
    arm0, angles0, constraint = dyn.arm0, dyn.angles0, dyn.constraint
    n, m, k = len(t), len(robot.actuators), len(base_v)
    q_out, qd_out, qdd_out = (np.empty((n, 3 + len(robot.arm_joints))) for _ in range(3))
    angle, rate = np.empty((n, k)), np.empty((n, k))
    applied, command, feedback, positions = (np.empty((n, m)) for _ in range(4))
    residual, energy = np.empty(n), np.empty(n)
    for i, y in enumerate(ys):
        q, v, a, pos, (tau, cmd, fb) = dyn.evaluate(float(t[i]), y)
        q_out[i] = np.concatenate([q[:3], arm0 + y[arm_v]])
        qd_out[i] = np.concatenate([v[:3], v[arm_v]])
        qdd_out[i] = np.concatenate([a[:3], a[arm_v]])
        angle[i] = angles0 + y[base_v]
        rate[i] = v[base_v]
        applied[i], command[i], feedback[i], positions[i] = tau, cmd, fb, pos
        residual[i] = np.max(np.abs(constraint.matrix(q) @ v))
        energy[i] = pin.computeKineticEnergy(model, data, q, v)
    return Simulation(t, q_out, qd_out, qdd_out, angle, rate, applied, command, feedback, positions, residual,
                      energy, evaluations)  # fmt: skip


def integrator(robot: Robot, options: SimulationOptions) -> str:
    """The solve_ivp method: ``options.method``, or for "auto" LSODA when joint friction acts, else DOP853."""
    if options.method != "auto":
        return options.method
    damping, friction = robot.dissipation()
    return "LSODA" if np.any(damping) or np.any(friction) else "DOP853"


def effort_limits(robot: Robot) -> Arr:
    """The effort limit of each actuator [N m or N] (:meth:`mobman.robot.Robot.actuator_limits`); inf where none."""
    return np.array([robot.actuator_limits(name).effort for name in robot.actuators])
