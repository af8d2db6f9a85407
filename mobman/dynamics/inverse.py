"""Torques over a whole motion: the wheel and hub torques of Eq. (14).

Two formulations, which agree for massless wheels:

- (a) (``torques(..., "a")``, alias :func:`paper_torques`): the paper's five coordinates, A(q) of Eq. (11),
  E(q) from virtual work (:mod:`mobman.dynamics.paper_model`), on the model with the
  wheels locked.
- (b) (``torques(..., "b")``, alias :func:`wheel_torques`; the constraint layer's raw
  solution with each wheel's contact force: :func:`wheel_solution`): the wheel joints as coordinates, the no-slip
  rows of each wheel derived from the URDF (:mod:`constraints.wheels`), and
  each actuator acting on its own joint.

Sign conventions (also in the README's "Conventions"): a positive wheel
torque drives the platform forward and a positive wheel rate rolls it
forward; a joint effort acts along the joint's positive axis (a torque about
it for a revolute joint, a force along it for a prismatic one). ``lam`` [N]
is the sideways force of the ground on the platform along its left normal
n(phi) = (-sin phi, cos phi): in formulation (a) it is Eq. (14)'s lambda
with A(q) = [sin phi, -cos phi, l_G, 0...] of Eq. (11), whose generalised
force -A^T lambda is that push; in (b) the sum over the wheels of their
contact forces along n(phi). The residual is A(q) q_dot [m/s]: the
sideways velocity of the axle's midpoint, positive to the right.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from constraints import (
    InverseDynamics,
    JointActuation,
    PlanarRollingConstraint,
    RollingWheelConstraint,
    inverse_dynamics,
)
from mobman.dynamics.paper_model import PaperActuation, PaperConstraint
from mobman.errors import DynamicsError, NonFiniteError
from mobman.motion import Motion
from mobman.robot.kinematics import wheel_accelerations, wheel_angles, wheel_rates
from mobman.robot.pinocchio_model import dissipative_efforts
from mobman.robot.robot import Robot


@dataclass(frozen=True)
class TorqueResult:
    """What the motors must deliver along a motion, and for which robot.

    Attributes:
        motion: the motion the torques produce.
        actuators: names of the columns of ``tau``: left wheel, right wheel, arm joints.
        tau: (N, 2 + n) [N m].
        lam: (N,) sideways force of the ground on the platform along n(phi), its left [N]
            (Eq. (14)'s lambda; see the module docstring).
        residual: (N,) A(q) q_dot of Eq. (11) [m/s]; zero when the wheels do not slip.
        wheel_rate: (N, 2) [rad/s]; wheel_acc: (N, 2) [rad/s^2]; wheel_angle: (N, 2) [rad].
        end_effector: (N, 3) world position of the end-effector frame [m].
        fit_residual: (N,) |E tau - A^T lambda - (M a + V)| [N or N m].
        robot: the robot the efforts are computed for (its limits, units and layout go with them).
        internal: on a base with redundant motors, (N, len(actuators), r) an orthonormal basis of the internal
            torques per state (efforts that move nothing: ``tau`` plus any combination of them gives the same
            motion); ``tau`` is the minimum-norm solution, orthogonal to them (unless ``robot.redundancy`` is
            "minimum_peak": :mod:`mobman.dynamics.redundancy`). None on a differential drive.
        notes: how the base's joints were found (steering accelerations...), one line each, for the summary.
        multipliers: on a base that is not a differential drive, (N, k) the multipliers of every wheel's rows of
            :class:`constraints.RollingWheelConstraint` (per-wheel ground forces); None on a differential drive.

    On a base that is not a differential drive (:mod:`mobman.dynamics.bases`) the wheel columns are
    ``robot.base_joints`` (every wheel, then every steering joint), ``lam`` is the ground's total force across
    the platform along n(phi) [N] and ``residual`` the norm |A(q) q_dot| of every wheel's no-slip rows [m/s].
    """

    motion: Motion
    actuators: tuple[str, ...]
    tau: NDArray[np.float64]
    lam: NDArray[np.float64]
    residual: NDArray[np.float64]
    wheel_rate: NDArray[np.float64]
    wheel_acc: NDArray[np.float64]
    wheel_angle: NDArray[np.float64]
    end_effector: NDArray[np.float64]
    fit_residual: NDArray[np.float64]
    robot: Robot
    internal: NDArray[np.float64] | None = None
    notes: tuple[str, ...] = ()
    multipliers: NDArray[np.float64] | None = None

    def actuator_states(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(positions, speeds), each (N, len(actuators)): every actuator's joint along the motion [rad or m,
        rad/s or m/s], in ``actuators`` order. A base's motors are picked by name among ``robot.base_joints`` (the
        wheel columns hold every base joint, unpowered wheels and steering joints among them); the arm's are the
        motion's coordinates after x, y, phi."""
        base = self.robot.base_joints
        n_base = len(self.robot.base_actuators)
        cols = [base.index(name) for name in self.actuators[:n_base]]
        positions = np.hstack([self.wheel_angle[:, cols], self.motion.q[:, 3:]])
        speeds = np.hstack([self.wheel_rate[:, cols], self.motion.q_dot[:, 3:]])
        return positions, speeds

    @property
    def max_residual(self) -> tuple[float, float]:
        """Largest |A(q) q_dot| [m/s] and the time it occurs [s]."""
        i = int(np.argmax(np.abs(self.residual)))
        return float(abs(self.residual[i])), float(self.motion.t[i])


def paper_formulation(robot: Robot) -> tuple[PaperConstraint, PaperActuation]:
    """Constraint and actuation of formulation (a) for ``robot``'s reduced model (one actuator per driven joint)."""
    model = robot.reduced_model
    r, b = robot.wheels[0].radius, robot.track
    joints = (robot.wheels[0].joint, robot.wheels[1].joint, *robot.driven_joints)
    return PaperConstraint(r, b, robot.reference_offset, model.nv - 3, model.nq), PaperActuation(r, b, joints)


def transmission(robot: Robot, joint_efforts: NDArray[np.float64], rates: NDArray[np.float64]) -> NDArray[np.float64]:
    """Actuator efforts from per-joint efforts (N, 2 + len(driven_joints)) at the joints' ``rates``.

    Each joint's URDF damping d and friction f add d v + f tanh(v / V_EPS)
    (:func:`mobman.robot.pinocchio_model.dissipative_efforts`) to the effort its motor
    spends (exact: the dissipative force acts along the joint, as the motor
    does, so it adds to that joint's effort and leaves the constraint forces
    unchanged). Then Eq. (T1) of :class:`constraints.CoupledActuation`:
    tau = C^T tau_joints, a leader's effort is its own plus each follower's
    times its multiplier.
    """
    damping, friction = robot.dissipation()
    total = dissipative_efforts(damping, friction, rates)
    total += joint_efforts
    if (*robot.base_actuators, *robot.driven_joints) == robot.actuators:  # C = I: no joint follows another
        return total
    return total @ robot.coupling_matrix()


def _wheels(robot: Robot, motion: Motion) -> tuple[NDArray[np.float64], ...]:
    r, b = robot.wheels[0].radius, robot.track
    phi = motion.q[:, 2]
    rate = wheel_rates(phi, motion.q_dot[:, :3], r=r, b=b)
    acc = wheel_accelerations(phi, motion.q_dot[:, :3], motion.q_ddot[:, :3], r=r, b=b)
    angle = wheel_angles(motion.t, rate)
    return rate, acc, angle


def end_effector_positions(robot: Robot, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """World (x, y, z) [m] of the end-effector frame for motion coordinates (N, 3 + n_arm), all at once."""
    return robot.end_effector_chain.positions(robot.reduced_configurations(q))


def _result(robot: Robot, motion: Motion, sol: InverseDynamics, lam: NDArray[np.float64], wheels,  # noqa: ANN001
            end_effector: NDArray[np.float64] | None = None, heading: tuple[NDArray[np.float64], ...] | None = None,
            ) -> TorqueResult:  # fmt: skip
    """A TorqueResult with the Eq. (11) residual and the end-effector positions of ``motion`` (unless the caller
    has them, ``end_effector``); ``heading``: cos phi, sin phi of the motion when the caller has them."""
    c, s = (np.cos(motion.q[:, 2]), np.sin(motion.q[:, 2])) if heading is None else heading
    qd = motion.q_dot
    residual = qd[:, 0] * s - qd[:, 1] * c + robot.reference_offset * qd[:, 2]  # Eq. (11)
    rate, acc, angle = wheels
    if end_effector is None:
        end_effector = end_effector_positions(robot, motion.q)
    return TorqueResult(
        motion=motion,
        actuators=robot.actuators,
        tau=transmission(robot, sol.tau, np.hstack([rate, robot.driven_rates(qd)])),
        lam=lam,
        residual=residual,
        wheel_rate=rate,
        wheel_acc=acc,
        wheel_angle=angle,
        end_effector=end_effector,
        fit_residual=sol.fit_residual,
        robot=robot,
    )


def paper_torques(robot: Robot, motion: Motion) -> TorqueResult:
    """Formulation (a) by name: ``torques(robot, motion, "a")``."""
    return torques(robot, motion, "a")


def wheel_torques(robot: Robot, motion: Motion) -> TorqueResult:
    """Formulation (b) by name: ``torques(robot, motion, "b")``."""
    return torques(robot, motion, "b")


def _formulation_a(robot: Robot, motion: Motion) -> TorqueResult:
    """Formulation (a): Eq. (14) in the paper's coordinates."""
    constraint, actuation = paper_formulation(robot)
    q, v, a = robot.reduced_state(motion.q, motion.q_dot, motion.q_ddot)
    sol = inverse_dynamics(robot.reduced_model, constraint, actuation, q, v, a)
    return _result(robot, motion, sol, sol.lam[:, 0], _wheels(robot, motion), robot.end_effector_chain.positions(q))


def wheels_have_inertia(robot: Robot) -> bool:
    """Do the wheel bodies carry mass or inertia? (Then only formulation (b) is exact.)"""
    model = robot.model
    for wheel in robot.wheels:
        inertia = model.inertias[model.getJointId(wheel.joint)]
        if inertia.mass > 0 or np.any(inertia.inertia != 0):
            return True
    return False


FORMULATIONS = ("auto", "a", "b", "general")


def torques(robot: Robot, motion: Motion, formulation: str = "auto") -> TorqueResult:
    """Wheel and joint efforts of any loaded robot along ``motion``: the one entry point.

    Args:
        formulation: "a" (the paper's coordinates, Eq. (11) and (14), exact for massless
            wheels), "b" (the wheel joints as coordinates, rows from the URDF's wheels: wheel
            inertia included), "general" (the assembly of every base, :mod:`mobman.dynamics.bases`: the
            wheel rates from A(q) v = 0, the rows from the wheel Jacobians) or "auto": (a) when the wheels
            are massless, else (b); on a base that is not a differential drive always "general" (a
            skid-steer base: :mod:`mobman.dynamics.skid_base`).

    Returns a :class:`TorqueResult` whose ``lam`` is, for both formulations, the
    sideways no-slip force [N] that the ground exerts on the platform along
    n(phi) = (-sin phi, cos phi), the platform's left: positive when the ground
    pushes the robot to its left (towards the centre of a left turn:
    lambda = m u omega for a rigid platform of mass m turning at forward speed u
    and rate omega). Every effort and multiplier is checked for finiteness.
    """
    from constraints import ConstraintError

    if formulation not in FORMULATIONS:
        raise DynamicsError(f"formulation must be one of {', '.join(FORMULATIONS)}, got {formulation!r}")
    _check_times(motion)
    n = len(robot.arm_joints) + 3
    if motion.q.shape[1] != n:
        raise DynamicsError(
            f"the motion has {motion.q.shape[1]} coordinates, the robot {n} (x_F, y_F, phi and "
            f"{len(robot.arm_joints)} joints: {', '.join(robot.arm_joints)})"
        )
    if not robot.is_differential:
        if formulation in ("a", "b"):
            raise DynamicsError(f"formulation {formulation!r} is the differential drive's; this is a "
                                f"{robot.base_kind} base (use auto or general)")  # fmt: skip
        formulation = "skid" if robot.base_kind == "skid_steer" else "general"
    elif formulation == "auto":
        formulation = "b" if wheels_have_inertia(robot) else "a"
    solvers = {"a": _formulation_a, "b": _formulation_b, "general": _general, "skid": _skid}
    try:
        result = solvers[formulation](robot, motion)
    except ConstraintError as exc:
        raise DynamicsError(f"the dynamics cannot be solved for this motion: {exc}") from exc
    _check_finite(result)
    return result


def _check_times(motion: Motion) -> None:
    """Times finite and strictly increasing, one per sample (a Motion built by hand need not be)."""
    t = np.asarray(motion.t, dtype=float)
    rows = {len(np.asarray(getattr(motion, k))) for k in ("q", "q_dot", "q_ddot", "joint_jerk")}
    if t.ndim != 1 or rows != {len(t)}:
        raise DynamicsError(f"the motion has {t.size} times for {sorted(rows)} samples: give one time per sample")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise DynamicsError(f"the motion's time t[{bad[0]}]={t[bad[0]]} s is not finite")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = back[0]
        raise DynamicsError(
            f"the motion's times must increase strictly: t[{i + 1}]={t[i + 1]} s follows t[{i}]={t[i]} s"
        )


def _check_finite(result: TorqueResult) -> None:
    t = result.motion.t
    for name in ("tau", "lam", "residual", "wheel_rate", "wheel_acc", "wheel_angle", "end_effector", "fit_residual"):
        values = np.asarray(getattr(result, name))
        bad = ~np.isfinite(values.reshape(len(t), -1))
        if bad.any():
            i = int(np.argmax(bad.any(axis=1)))
            raise NonFiniteError(
                name, float(t[i]), "the motion's values overflow the dynamics: check its magnitudes and units"
            )


def _general(robot: Robot, motion: Motion) -> TorqueResult:
    """Every ideal base through one assembly (:func:`mobman.dynamics.bases.base_solution`)."""
    from mobman.dynamics.bases import base_solution

    sol = base_solution(robot, motion)
    kin = sol.kinematics
    phi = motion.q[:, 2]
    sideways = -np.sin(phi) * sol.ground_force[:, 0] + np.cos(phi) * sol.ground_force[:, 1]
    if robot.is_differential:
        qd = motion.q_dot
        residual = qd[:, 0] * np.sin(phi) - qd[:, 1] * np.cos(phi) + robot.reference_offset * qd[:, 2]  # Eq. (11)
    else:
        residual = kin.residual
    motor_rates = kin.rate[:, [kin.joints.index(m) for m in robot.base_actuators]]
    rates = np.hstack([motor_rates, robot.driven_rates(motion.q_dot)])
    redundant = sol.internal.shape[2] if sol.internal.ndim == 3 else 0
    notes = []
    if kin.steering_acc_rule:
        notes.append(f"steered wheels: angles and rates exact from the platform motion; accelerations by "
                     f"{kin.steering_acc_rule}")  # fmt: skip
    if any(w.role == "caster" for w in robot.base.wheels) if robot.base is not None else False:
        notes.append("casters: swivel angles integrated from 0 (their ODE), rates and accelerations exact")
    tau = transmission(robot, sol.tau, rates)
    multipliers = sol.lam
    if redundant and robot.redundancy == "minimum_peak":
        from mobman.dynamics.redundancy import minimum_peak

        limits = np.array([robot.actuator_limits(name).effort for name in robot.actuators])
        peak = minimum_peak(tau, sol.internal, limits, robot.actuators)
        multipliers = internal_multipliers(robot, motion, kin, sol.lam, peak - tau)
        tau = peak
        notes.append("redundant motors: the least peak utilisation |tau_i| / effort limit, state by state "
                     "(redundancy = 'minimum_peak'; of its minimisers, the nearest the minimum-norm one)")
    return TorqueResult(
        motion=motion,
        actuators=robot.actuators,
        tau=tau,
        lam=np.asarray(sideways, dtype=float),
        residual=np.asarray(residual, dtype=float),
        wheel_rate=kin.rate,
        wheel_acc=kin.acc,
        wheel_angle=kin.angle,
        end_effector=end_effector_positions(robot, motion.q),
        fit_residual=sol.fit_residual,
        robot=robot,
        internal=sol.internal if redundant else None,
        notes=tuple(notes),
        multipliers=None if robot.is_differential else multipliers,
    )


def internal_multipliers(robot: Robot, motion: Motion, kin, lam: NDArray[np.float64],  # noqa: ANN001
                         change: NDArray[np.float64]) -> NDArray[np.float64]:  # fmt: skip
    """The wheels' multipliers after internal torques ``change`` (N, m) are added: they move nothing
    (S^T E change = 0), so E change = A^T d lambda, the wheels pushing against each other through the ground."""
    from constraints import JointActuation, RollingWheelConstraint

    q, _, _ = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, kin.angle, kin.rate, kin.acc)
    mats = RollingWheelConstraint(robot.model, list(robot.wheels)).matrices(q)
    joints = (*robot.base_actuators, *robot.driven_joints)
    e = JointActuation(robot.model, joints).matrices(q)
    motors = len(robot.base_actuators)  # the internal torques are the base motors' (the arm's are not redundant)
    on_joints = np.zeros((len(q), len(joints)))
    on_joints[:, :motors] = change[:, :motors]
    push = (e @ on_joints[..., None])[..., 0]
    return lam + np.stack([np.linalg.lstsq(a.T, p, rcond=None)[0] for a, p in zip(mats, push)])


def _skid(robot: Robot, motion: Motion) -> TorqueResult:
    """A skid-steer base: the published sliding model (:mod:`mobman.dynamics.skid_base`), never ideal rolling."""
    try:
        from mobman.dynamics.skid_base import skid_torques  # type: ignore[attr-defined]
    except ImportError as exc:
        raise DynamicsError(
            "torques of a skid_steer base need its sliding-friction model (an ideal rolling model would be wrong), "
            "which this mobman does not have yet"
        ) from exc
    return skid_torques(robot, motion)  # type: ignore[no-any-return]


def _formulation_b(robot: Robot, motion: Motion) -> TorqueResult:
    """Formulation (b) as a TorqueResult; ``lam`` the sideways force (module docstring of :func:`torques`)."""
    wheels = rate, acc, angle = _wheels(robot, motion)
    q, v, a = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, angle, rate, acc)
    sol = _wheel_solve(robot, q, v, a)
    c, s = heading = np.cos(motion.q[:, 2]), np.sin(motion.q[:, 2])
    sideways = np.zeros(len(c))  # the world (x, y) force on wheel i is -lam[:, 2i:2i + 2]; n(phi) = (-sin, cos)
    for i in range(len(robot.wheels)):
        sideways = sideways + (sol.lam[:, 2 * i] * -s + sol.lam[:, 2 * i + 1] * c)
    lam = -sideways
    return _result(robot, motion, sol, lam, wheels, robot.full_end_effector_chain.positions(q), heading)


def wheel_solution(
    robot: Robot, motion: Motion, wheels: tuple[NDArray[np.float64], ...] | None = None
) -> InverseDynamics:
    """Formulation (b): wheel joints as coordinates, no-slip rows from the URDF's wheels.

    The wheel states come from the rolling rates of the motion. Returns the
    constraint layer's result; ``tau`` columns are one effort per joint, the wheels then
    ``robot.driven_joints`` (before joint friction and couplings: :func:`transmission`),
    ``lam`` has two columns per wheel, the rows world x and world y of the
    wheel's contact velocity: -lam[:, 2i:2i + 2] is the world (x, y) force [N]
    the ground exerts on wheel i (the sideways split between two wheels on one
    axle is the minimum-norm one; their sum is determined).

    The rows come from the wheel geometry for all states at once
    (:class:`constraints.PlanarRollingConstraint`) when the wheels hang on the
    root body, else from the wheel Jacobians state by state.
    """
    rate, acc, angle = _wheels(robot, motion) if wheels is None else wheels
    return _wheel_solve(robot, *robot.full_state(motion.q, motion.q_dot, motion.q_ddot, angle, rate, acc))


def _wheel_solve(robot: Robot, q: NDArray[np.float64], v: NDArray[np.float64], a: NDArray[np.float64]
                 ) -> InverseDynamics:  # fmt: skip
    """:func:`wheel_solution` for the full model's states."""
    constraint: PlanarRollingConstraint | RollingWheelConstraint | None = robot.planar_wheel_rows
    if constraint is None:  # e.g. a wheel behind a suspension joint: the general path
        constraint = RollingWheelConstraint(robot.model, robot.wheels)
    joints = (robot.wheels[0].joint, robot.wheels[1].joint, *robot.driven_joints)
    actuation = JointActuation(robot.model, joints)
    return inverse_dynamics(robot.model, constraint, actuation, q, v, a)
