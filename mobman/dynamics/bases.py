"""Inverse kinematics and torques of every ideal wheeled base: mecanum, steered, caster, and the differential drive.

The platform motion (x_F, y_F, phi) and the arm's come from the motion; the base's own joints follow from
the wheels' no-slip rows A(q) v = 0 (:class:`constraints.RollingWheelConstraint`, Campion et al., 1996):

- steering angles of steered wheels (role ``steered``): algebraic. The wheel's sideways row holds only when its
  axle is perpendicular to the velocity v_P of its steering axis' point P (for PR2's pairs beside the axis too:
  their offset lies along the axle), so beta = angle(v_P) - pi/2 - angle(a_0), the branch (mod pi) nearest the
  previous sample; where P stands still the angle is held (back-filled from the first moving sample at the
  start). The rate is exact from the platform's velocity and acceleration, beta_dot = (v_P x v_P')_z / |v_P|^2;
  the acceleration is its exact derivative, beta_ddot = (v_P x v_P'')_z / |v_P|^2 - 2 beta_dot (v_P . v_P') /
  |v_P|^2 (v_P'' from the platform's jerk, :attr:`mobman.motion.Motion.platform_jerk`: polynomial, soft-motion
  and per-axis platforms give it, and motions retimed from them); a motion without jerk (unicycle, path and
  waypoint platforms, a recorded motion) gets the second-order finite difference of the exact rates
  (``numpy.gradient``), stated in the summary.
- swivel angles of off-centred casters (role ``caster``, trail d): an ODE from the initial angle (0 unless given,
  the URDF's), s beta_dot = a(beta) . v_P / d - phi_dot (the caster's sideways row), integrated by DOP853 on the
  platform motion's cubic Hermite interpolant (the samples' velocities and accelerations) at 1e-10.
- a motion that gives its base's angles (:attr:`mobman.motion.Motion.base_angle`: a retimed path's, functions
  of s) has them used instead of the two rules above and of the spins' integration below.
- wheel spins and caster swivel rates: the least-squares solution of A_u v_u = -A_k v_k (u: the spins and the
  casters' swivels, k: platform, arm and steered joints), then the accelerations as its exact time derivative,
  v_u' = A_u^+ (-(A_k a_k + A_dot v)) + (A_u^T A_u)^-1 A_u_dot^T r (r = -A v, the residual: the second term
  vanishes on a motion the base can make), the casters' swivel accelerations included; A_dot v is the rows'
  drift, A_u_dot turns with each wheel's yaw (:func:`_unknown_rate`). The residual |A v| after the solve is
  the constraint residual.

The efforts solve Eq. (14) on the full model (wheels and steering joints free, each motor on its own joint:
:class:`constraints.JointActuation`); with more motors than free motions (four mecanum wheels, eight caster
motors) the projected Eq. (14) S^T E tau = S^T h has a family of solutions tau + N z (N: the null space of
S^T E, internal torques that move nothing) and the minimum-norm one is taken (the pseudo-inverse), orthogonal
to N; the dimension of N is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import JointActuation, RollingWheelConstraint, Wheel, inverse_dynamics
from mobman.errors import DynamicsError
from mobman.motion import Motion
from mobman.robot.bases import BaseWheel
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]
STEER_JUMP = 0.5
"""[rad] Largest steering change between two samples: beyond, the wheel's direction jumps (the point stops and
leaves in another direction) and the motion is refused."""
STILL = 1e-9
"""[m/s] A steering point slower than this (and than 1e-9 of the motion's largest speed) stands still."""
SWIVEL_TOL = 1e-10
"""Relative and absolute tolerance of the casters' swivel integration [rad]."""
FD_RULE = "second-order finite differences of the exact steering rates"
"""How steering accelerations are found on a platform motion that gives no jerk."""
IK_TOL = 1e-8
"""[m/s] A base whose no-slip rows leave more than this residual after the solve cannot make the motion."""


@dataclass(frozen=True)
class BaseMotion:
    """The base's joints along a motion.

    Attributes:
        joints: the base's joints (``robot.base_joints``: wheels, then steering joints).
        angle, rate, acc: (N, len(joints)) [rad, rad/s, rad/s^2].
        residual: (N,) |A(q) v| after the solve [m/s].
        steering_acc_rule: how the steered wheels' steering accelerations were found ("" when there are none).
    """

    joints: tuple[str, ...]
    angle: Arr
    rate: Arr
    acc: Arr
    residual: Arr
    steering_acc_rule: str = ""


def _rot(phi: Arr, vec: Arr) -> Arr:
    """R(phi)^T vec for stacks: world to body (N, 2)."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([c * vec[:, 0] + s * vec[:, 1], -s * vec[:, 0] + c * vec[:, 1]], -1)


def _perp(u: Arr) -> Arr:
    """z x u for stacks of planar vectors (N, 2)."""
    return np.stack([-u[:, 1], u[:, 0]], -1)


def _point_velocity(pose: Arr, vel: Arr, acc: Arr, pivot: tuple[float, float],
                    jerk: Arr | None = None) -> tuple[Arr, Arr, Arr | None]:  # fmt: skip
    """Body-frame velocity of the platform point at ``pivot`` and its first two time derivatives in the body frame
    (the second None without ``jerk``).

    u = R(phi)^T v, u' = R^T a - w z x u, u'' = R^T j - w z x R^T a - w' z x u - w z x u'; the point adds
    w z x p, w' z x p and w'' z x p.
    """
    phi, wz, az = pose[:, 2], vel[:, 2], acc[:, 2]
    u = _rot(phi, vel[:, :2])
    du = _rot(phi, acc[:, :2]) - wz[:, None] * _perp(u)
    p = np.asarray(pivot)
    zp = np.array([-p[1], p[0]])  # z x p
    ddv = None
    if jerk is not None:
        ra = _rot(phi, acc[:, :2])
        ddu = _rot(phi, jerk[:, :2]) - wz[:, None] * _perp(ra) - az[:, None] * _perp(u) - wz[:, None] * _perp(du)
        ddv = ddu + jerk[:, 2:3] * zp
    return u + wz[:, None] * zp, du + az[:, None] * zp, ddv


def steering_angles(wheel: BaseWheel, t: Arr, pose: Arr, vel: Arr, acc: Arr, jerk: Arr | None = None,
                    given: Arr | None = None) -> tuple[Arr, Arr, Arr]:  # fmt: skip
    """Steering angle, rate and acceleration of a steered wheel (module docstring) [rad, rad/s, rad/s^2]; the
    acceleration exact with the platform's ``jerk`` (N, 3), else finite differences of the exact rates.

    ``given`` (N,) [rad]: the angles the motion gives (:attr:`mobman.motion.Motion.base_angle`): each moving
    sample takes the branch (mod pi) nearest it, a still one takes it (instead of holding the last)."""
    vp, dvp, ddvp = _point_velocity(pose, vel, acc, wheel.pivot, jerk)
    speed = np.hypot(vp[:, 0], vp[:, 1])
    moving = speed > max(STILL, 1e-9 * float(speed.max(initial=0.0)))
    a0 = math.atan2(wheel.axis[1], wheel.axis[0])
    s = wheel.steering_sign
    raw = s * (np.arctan2(vp[:, 1], vp[:, 0]) - math.pi / 2 - a0)
    angle = np.zeros(len(t))
    rate = np.zeros(len(t))
    if given is not None:
        angle = np.where(moving, raw + math.pi * np.round((given - raw) / math.pi), given)
    elif moving.any():
        first = int(np.argmax(moving))
        previous = 0.0
        for i in range(len(t)):
            if moving[i]:
                value = raw[i] + math.pi * round((previous - raw[i]) / math.pi)  # the branch nearest the last
                if i > first and abs(value - previous) > STEER_JUMP:
                    raise DynamicsError(
                        f"the steering joint {wheel.steering!r} must turn by {abs(value - previous):.3g} rad between "
                        f"t={t[i - 1]:.6g} s and t={t[i]:.6g} s: its wheel's direction jumps (the point stops and "
                        "leaves in another direction, or the samples are too coarse for the motion)"
                    )
                previous = value
            elif i < first:
                value = raw[first] + math.pi * round(-raw[first] / math.pi)
                previous = value
            else:
                value = previous
            angle[i] = value
    if moving.any():
        cross = vp[:, 0] * dvp[:, 1] - vp[:, 1] * dvp[:, 0]
        square = np.where(moving, speed**2, 1.0)
        rate = np.where(moving, s * cross / square, 0.0)
        if ddvp is not None:
            cross2 = vp[:, 0] * ddvp[:, 1] - vp[:, 1] * ddvp[:, 0]
            dot = np.sum(vp * dvp, axis=1)
            exact = s * (cross2 / square - 2.0 * cross * dot / square**2)
            return angle, rate, np.where(moving, exact, 0.0)
    if ddvp is not None:
        return angle, rate, np.zeros(len(t))
    accel = np.gradient(rate, t, edge_order=2) if len(t) > 2 else np.zeros(len(t))
    return angle, rate, accel


def swivel_angles(wheel: BaseWheel, motion: Motion, initial: float = 0.0) -> Arr:
    """A caster's swivel angle along the motion [rad]: the ODE of the module docstring from ``initial``."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicHermiteSpline

    t = motion.t
    if len(t) < 2:
        return np.full(len(t), float(initial))
    pose = CubicHermiteSpline(t, motion.q[:, :3], motion.q_dot[:, :3])
    vel = CubicHermiteSpline(t, motion.q_dot[:, :3], motion.q_ddot[:, :3])
    a0 = math.atan2(wheel.axis[1], wheel.axis[0])
    s, d = wheel.steering_sign, wheel.trail
    p = np.asarray(wheel.pivot)

    def rate(time: float, beta: Arr) -> Arr:
        x = pose(time)
        v = vel(time)
        c, sn = math.cos(x[2]), math.sin(x[2])
        u = np.array([c * v[0] + sn * v[1], -sn * v[0] + c * v[1]]) + v[2] * np.array([-p[1], p[0]])
        angle = a0 + s * beta[0]
        return np.array([s * ((math.cos(angle) * u[0] + math.sin(angle) * u[1]) / d - v[2])])

    sol = solve_ivp(rate, (t[0], t[-1]), [float(initial)], method="DOP853", t_eval=t, rtol=SWIVEL_TOL,
                    atol=SWIVEL_TOL)  # fmt: skip
    if not sol.success:
        raise DynamicsError(f"the swivel of {wheel.steering!r} cannot be integrated: {sol.message}")
    return np.asarray(sol.y[0], dtype=float)


def base_kinematics(robot: Robot, motion: Motion, swivels: dict[str, float] | None = None) -> BaseMotion:
    """The base's joint angles, rates and accelerations along ``motion`` (module docstring), checked.

    ``swivels``: the casters' initial swivel angles [rad] by swivel joint (default 0, the URDF's). A motion that
    gives its base's angles (:attr:`mobman.motion.Motion.base_angle`) has them used (a steered wheel's on the
    branch of its exact angle), the rates and accelerations still solved from its samples.
    """
    if robot.base is None:
        raise DynamicsError(f"{robot.name} has no base description")
    base = robot.base
    joints = robot.base_joints
    n, k = len(motion.t), len(joints)
    given_angle = _given_angles(motion, (n, k))
    angle, rate, acc = np.zeros((n, k)), np.zeros((n, k)), np.zeros((n, k))
    pose, vel, accel = motion.q[:, :3], motion.q_dot[:, :3], motion.q_ddot[:, :3]
    jerk = getattr(motion, "platform_jerk", None)
    given = dict(swivels or {})
    unknown = [name for name in given if name not in base.steering_joints]
    if unknown:
        raise DynamicsError(f"swivel angle given for {unknown[0]!r}, which is not a caster's swivel of {robot.name}")
    steered_rule = ""
    known_steering = []
    for name in base.steering_joints:
        wheel = next(w for w in base.wheels if w.steering == name)
        col = joints.index(name)
        if wheel.role == "steered":
            angle[:, col], rate[:, col], acc[:, col] = steering_angles(
                wheel, motion.t, pose, vel, accel, jerk, None if given_angle is None else given_angle[:, col]
            )
            known_steering.append(col)
            exact = "exact differentiation (the platform motion's jerk)"
            steered_rule = exact if jerk is not None else f"{FD_RULE} (no platform jerk)"
        elif given_angle is not None:
            angle[:, col] = given_angle[:, col]
        else:
            angle[:, col] = swivel_angles(wheel, motion, given.get(name, 0.0))
    model = robot.model
    constraint = RollingWheelConstraint(model, list(robot.wheels))
    idx = [model.joints[model.getJointId(name)].idx_v for name in joints]
    unknown_cols = [c for c in range(k) if c not in known_steering]
    u_idx = [idx[c] for c in unknown_cols]
    residual = np.zeros(n)
    # every state at once: the columns solved for below are still 0 here, and the wheels' spin angles (0 until
    # integrated after the loop) do not move their contacts
    qs, vs, accs = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, angle, rate, acc)
    for i in range(n):
        q, v, a = qs[i : i + 1], vs[i : i + 1], accs[i : i + 1]
        mat = constraint.matrix(q[0])
        a_u = mat[:, u_idx]
        v0 = v[0].copy()
        v0[u_idx] = 0.0
        solution = np.linalg.lstsq(a_u, -mat @ v0, rcond=None)[0]
        rate[i, unknown_cols] = solution
        v0[u_idx] = solution
        residual[i] = float(np.linalg.norm(mat @ v0))
        a0 = a[0].copy()
        a0[u_idx] = 0.0
        slip = -(mat @ v0)
        rate_u = _unknown_rate(constraint, v0, a_u)  # after matrix(q): the Jacobians are q's
        rhs = -(mat @ a0) - constraint.drift(q[0], v0)
        acc[i, unknown_cols] = np.linalg.lstsq(a_u, rhs, rcond=None)[0] + np.linalg.solve(a_u.T @ a_u, rate_u.T @ slip)
    wheel_cols = [joints.index(w.joint) for w in base.wheels]
    spins = _integrate(motion.t, rate[:, wheel_cols]) if given_angle is None else given_angle[:, wheel_cols]
    angle[:, wheel_cols] = spins
    return BaseMotion(joints, angle, rate, acc, residual, steered_rule)


def _given_angles(motion: Motion, shape: tuple[int, int]) -> Arr | None:
    """The motion's base angles (:attr:`mobman.motion.Motion.base_angle`), checked: None when it gives none."""
    given = getattr(motion, "base_angle", None)
    if given is None:
        return None
    values = np.asarray(given, dtype=float)
    if values.shape != shape or not np.all(np.isfinite(values)):
        raise DynamicsError(f"the motion's base angles must be {shape[0]} x {shape[1]} finite values (one per "
                            f"sample and base joint), got shape {values.shape}")  # fmt: skip
    return values


def _unknown_rate(constraint: RollingWheelConstraint, v: Arr, a_u: Arr) -> Arr:
    """d/dt of A(q)'s columns ``a_u`` of wheel spins and caster swivels, after ``constraint.matrix(q)``.

    Such a column of a standard wheel's (world x, y) rows is a horizontal vector fixed in the wheel's yawing
    frame (r z x a for its spin, s z x o for the swivel carrying it, o the contact's offset from the axis), so
    it turns at the yaw rate omega_z of the body carrying the wheel (the platform or the swivel: the spin does
    not turn its own axis): d/dt col = omega_z z x col. A Swedish wheel's row turns with it (u^T col is
    constant): 0.
    """
    model, data = constraint.model, constraint.data
    out = np.zeros_like(a_u)
    row = 0
    for wheel in constraint.wheels:
        if wheel.roller_angle is not None:
            row += 1
            continue
        parent = model.parents[model.getJointId(wheel.joint)]  # the spin turns its own axis nowhere
        yaw = float(pin.getJointJacobian(model, data, parent, pin.LOCAL_WORLD_ALIGNED)[5] @ v)
        col = a_u[row : row + 2]
        out[row], out[row + 1] = -yaw * col[1], yaw * col[0]
        row += 2
    return out


def _integrate(t: Arr, rates: Arr) -> Arr:
    from mobman.robot.kinematics import wheel_angles

    return wheel_angles(t, rates)


@dataclass(frozen=True)
class BaseSolution:
    """Eq. (14) on a base's full model.

    Attributes:
        kinematics: the base's joints (:class:`BaseMotion`).
        joints: the effort columns of ``tau``: the base's motors, then ``robot.driven_joints``.
        tau: (N, len(joints)) joint efforts [N m or N] before joint friction and couplings.
        lam: (N, k) the multipliers (rows of :class:`constraints.RollingWheelConstraint`).
        ground_force: (N, 2) the ground's total force on the robot, world (x, y) [N]: -(A^T lambda) on x, y.
        fit_residual: (N,) |E tau - A^T lambda - h|.
        internal: (N, len(joints), r) an orthonormal basis of the internal torques (the null space of S^T E)
            per state: tau + internal z moves the robot the same way; tau is orthogonal to it (minimum norm).
    """

    kinematics: BaseMotion
    joints: tuple[str, ...]
    tau: Arr
    lam: Arr
    ground_force: Arr
    fit_residual: Arr
    internal: Arr


def base_solution(robot: Robot, motion: Motion, swivels: dict[str, float] | None = None) -> BaseSolution:
    """The base's kinematics, then Eq. (14) with every wheel's rows and each motor on its joint (module docstring)."""
    kin = base_kinematics(robot, motion, swivels)
    q, v, a = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, kin.angle, kin.rate, kin.acc)
    constraint = RollingWheelConstraint(robot.model, [Wheel(w.joint, w.radius, w.roller_angle) for w in robot.wheels])
    joints = (*robot.base_actuators, *robot.driven_joints)
    actuation = JointActuation(robot.model, joints)
    sol = inverse_dynamics(robot.model, constraint, actuation, q, v, a)
    _require_balance(robot, motion, sol.fit_residual)
    mats = constraint.matrices(q)
    generalised = -(np.swapaxes(mats, 1, 2) @ sol.lam[..., None])[..., 0]
    root = robot.model.joints[robot.model.getJointId("root_joint")].idx_v
    e = actuation.matrix(q[0])
    null = constraint.null_spaces(q, mats)
    return BaseSolution(kin, joints, sol.tau, sol.lam, generalised[:, root : root + 2], sol.fit_residual,
                        internal_torques(np.swapaxes(null, 1, 2) @ e))  # fmt: skip


UNBALANCED = 1e-6
"""[-] Largest fit residual of Eq. (14), as a fraction of the robot's weight (plus 1 N), the motors may leave."""


def _require_balance(robot: Robot, motion: Motion, fit: Arr) -> None:
    """Refuse a motion the base's motors cannot produce: Eq. (14) left unbalanced (a platform direction no motor
    drives, e.g. every mecanum roller at the same angle), where least squares would give huge, wrong torques."""
    weight = 9.81 * sum(inertia.mass for inertia in robot.model.inertias)
    worst = int(np.argmax(fit)) if len(fit) else 0
    if len(fit) and not float(fit[worst]) <= UNBALANCED * (1.0 + weight):
        raise DynamicsError(
            f"the {robot.base_kind} base's motors cannot produce this motion: Eq. (14) stays unbalanced by "
            f"{float(fit[worst]):.3g} N at t={float(motion.t[worst]):.6g} s (a direction of the platform or of a joint "
            "that no motor drives: check roller_angles and the transmissions)"
        )


def internal_torques(p: Arr) -> Arr:
    """Orthonormal bases (N, m, r) of the null spaces of the projected actuation p = S^T E (N, d, m): the efforts
    that move nothing (r = 0 when every motor is needed); r is the largest over the states."""
    from constraints.nullspace import rank_threshold

    n, d, m = p.shape
    if m <= d:
        return np.zeros((n, m, 0))
    _, sv, vt = np.linalg.svd(p, full_matrices=True)
    ranks = np.count_nonzero(sv > rank_threshold(sv[:, :1]), axis=1)
    r = m - int(ranks.min())
    return np.swapaxes(vt[:, m - r :, :], 1, 2)


def energy_rate(robot: Robot, q: Arr, v: Arr, a: Arr, step: float = 1e-3) -> Arr:
    """d/dt (kinetic + potential energy) [W] of ``robot.model`` at states (N, nq), (N, nv), (N, nv).

    v^T M(q) a (CRBA) plus the change of E(q, v) along q at fixed v, by a fourth-order central difference of
    E(q + eps v, v) (``pin.integrate``; error about step^4): independent of the RNEA the efforts come from.
    """
    model = robot.model
    data = model.createData()

    def energy(qq: Arr, vv: Arr) -> float:
        return float(pin.computeKineticEnergy(model, data, qq, vv) + pin.computePotentialEnergy(model, data, qq))

    out = np.empty(len(q))
    for i in range(len(q)):
        m = pin.crba(model, data, q[i])
        m = np.triu(m) + np.triu(m, 1).T
        at = [energy(pin.integrate(model, q[i], k * step * v[i]), v[i]) for k in (-2, -1, 1, 2)]
        along = (at[0] - 8 * at[1] + 8 * at[2] - at[3]) / (12 * step)
        out[i] = v[i] @ m @ a[i] + along
    return out
