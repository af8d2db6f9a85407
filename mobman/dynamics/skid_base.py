"""Skid-steered robots: the model of Kozlowski and Pazderski (2004) on the whole robot, its arm included.

:mod:`mobman.dynamics.skid_steer` holds the model for a rigid body; here it acts on any Pinocchio model
whose root is the planar joint (world x_F, y_F, phi) and whose skid-steered wheels are free joints.

- Kinematics. The ICR lies on the base's x axis at x_ICR from F: the ICR row v_y + x_ICR omega = 0 (v_x,
  v_y the velocity of F in the heading frame, omega = phi_dot). Each wheel rolls without longitudinal
  slip, r s_i theta_dot_i = v_x - omega y_i (s_i = +1 when its joint axis is the base's +y, -1 for -y),
  and slides sideways at v_y,i = v_y + omega x_i; (x_i, y_i) is its contact in the heading frame from F.
- Friction (Kozlowski and Pazderski's Coulomb model): on the base at each contact, -f_r N_i sgn(v_x,i)
  along the heading (rolling resistance, v_x,i = v_x - omega y_i) and -mu N_i sgn(v_y,i) sideways
  (lateral friction); sgn(v) ~ tanh(v / V_SMOOTH). Their generalised force Q (on the root's three
  coordinates) dissipates sum_i f_r N_i v_x,i sgn(v_x,i) + mu N_i v_y,i sgn(v_y,i) >= 0 [W].
- Dynamics: Eq. (14) with that force, M a + V = E tau - A^T lambda + Q, A the wheels' longitudinal rows
  then the ICR row, solved by the orthogonal complement (:func:`constraints.solve_constrained`). The
  wheels of one side share their torque by the minimum-norm rule (equal torques where the wheels are
  alike: Kozlowski and Pazderski's one torque per side). -lambda_ICR is the ground's sideways force at
  the ICR that the ICR assumption needs beyond friction [N]: large values mean the assumed x_ICR is far
  from where the friction would put it.
- Normal loads N_i: the ground's reaction on the whole robot (its centroidal momentum rate, wheels
  spinning, arm moving) with its centre of pressure at the zero-moment point, shared over the wheel
  contacts by the minimum-norm rule (an equal-stiffness suspension: the contact analysis' default rule,
  :func:`mobman.analysis.contact.loads.minimum_norm_loads`), sample by sample.

Limits (said in every summary): flat ground; Coulomb friction with one coefficient per direction and no
dependence on speed; no longitudinal slip; a constant x_ICR (in reality it moves with the turn rate and
the loads); the smoothed sign makes a wheel at rest carry no friction.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields, replace

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import InverseDynamics, JointActuation, orthogonal_complements, solve_constrained
from constraints.inverse import batched_rnea
from mobman.dynamics.inverse import TorqueResult, _result
from mobman.dynamics.skid_steer import V_SMOOTH
from mobman.errors import DynamicsError
from mobman.motion import Motion
from mobman.robot.kinematics import wheel_angles
from mobman.robot.robot import Robot
from mobman.robot.skid_friction import SkidFriction

Arr = NDArray[np.float64]


@dataclass(frozen=True)
class SkidWheel:
    """A skid-steered wheel.

    Attributes:
        joint: its spin joint (one velocity).
        x, y: its ground contact in the heading frame, from F (x ahead, y left) [m].
        radius: r [m].
        sign: +1 when the joint axis is the base's +y (a positive rate rolls it forward), -1 for -y.
    """

    joint: str
    x: float
    y: float
    radius: float
    sign: float


@dataclass(frozen=True)
class SkidSolution:
    """The skid-steer model along a motion (N samples, K wheels).

    Attributes:
        tau: (N, m) joint efforts: the wheels (in ``wheels`` order), then the other actuated joints
            [N m or N] (before joint friction and couplings).
        side_torques: (N, 2) the left (y > 0) and right wheels' summed torques, each signed to drive forward
            [N m].
        longitudinal: (N, K) the ground's force on each wheel along the heading (its traction) [N].
        lateral_force: (N,) -lambda_ICR: the ground's sideways force (to the left) at the ICR that the ICR
            assumption needs beyond friction [N].
        loads: (N, K) normal loads [N]; dissipated: (N,) the power the friction takes [W].
        rolling, sliding: (N, K) each wheel's longitudinal and sideways velocity over the ground [m/s].
        icr_residual: (N,) v_y + x_ICR omega [m/s]; fit_residual: (N,) |E tau - A^T lambda - (M a + V - Q)|.
    """

    tau: Arr
    side_torques: Arr
    longitudinal: Arr
    lateral_force: Arr
    loads: Arr
    dissipated: Arr
    rolling: Arr
    sliding: Arr
    icr_residual: Arr
    fit_residual: Arr


def _heading_twist(q: Arr, v: Arr) -> tuple[Arr, Arr, Arr, Arr, Arr]:
    """cos phi, sin phi and F's velocity (v_x, v_y) in the heading frame, omega, from the root's coordinates."""
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    return c, s, c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1], v[:, 2]


def skid_wheel_states(wheels: Sequence[SkidWheel], t: Arr, q: Arr, v: Arr, a: Arr) -> tuple[Arr, Arr, Arr]:
    """Wheel rates [rad/s], accelerations [rad/s^2] and angles [rad] (each (N, K)) of a platform motion.

    ``q``, ``v``, ``a``: the root's (x_F, y_F, phi) and their rates (N, 3). theta_dot_i = s_i (v_x - omega
    y_i) / r_i, and its rate with dv_x/dt = cos phi x_ddot + sin phi y_ddot + omega v_y.
    """
    c, s, vx, vy, w = _heading_twist(q, v)
    vx_dot = c * a[:, 0] + s * a[:, 1] + w * vy
    y = np.array([wh.y for wh in wheels])
    scale = np.array([wh.sign / wh.radius for wh in wheels])
    rate = (vx[:, None] - w[:, None] * y) * scale
    acc = (vx_dot[:, None] - a[:, 2:3] * y) * scale
    return rate, acc, wheel_angles(t, rate)


def ground_loads(model: pin.Model, q: Arr, v: Arr, a: Arr, contacts: Arr, ground_z: float) -> Arr:
    """(N, K) normal loads [N] at ``contacts`` (K, 2) (heading frame from F) along the full-model states.

    The ground's force F = dh_lin/dt - m g and moment about the centre of mass dh_ang/dt (Pinocchio's
    centroidal momentum rate), its centre of pressure at the ZMP p = c - (h F_x + N_y, h F_y - N_x) / F_z
    (h the centre of mass's height above ``ground_z``), shared by the minimum-norm rule: the loads in the
    span of (1, x_k, y_k) with sum N_k = F_z and sum N_k (p_k - p) = 0.
    """
    data = model.createData()
    n = len(q)
    gravity = np.asarray(model.gravity.linear)
    basis = np.vstack([np.ones(len(contacts)), contacts.T])  # (3, K)
    spread = np.linalg.pinv(basis)  # (K, 3)
    loads = np.empty((n, len(contacts)))
    for i in range(n):  # Pinocchio has no batched centroidal call
        rate = pin.computeCentroidalMomentumTimeVariation(model, data, q[i], v[i], a[i]).vector
        mass = float(data.mass[0])
        com = data.com[0]
        force, moment = rate[:3] - mass * gravity, rate[3:]
        if not force[2] > 0:
            raise DynamicsError(f"the ground does not push the robot up at sample {i} (F_z = {force[2]:.4g} N)")
        h = com[2] - ground_z
        zmp = com[:2] - np.array([h * force[0] + moment[1], h * force[1] - moment[0]]) / force[2]
        d = zmp - q[i, :2]
        c, s = np.cos(q[i, 2]), np.sin(q[i, 2])
        local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
        loads[i] = spread @ (force[2] * np.array([1.0, local[0], local[1]]))
    return loads


def skid_solution(
    model: pin.Model,
    wheels: Sequence[SkidWheel],
    actuated: Sequence[str],
    q: Arr,
    v: Arr,
    a: Arr,
    loads: Arr,
    rolling_resistance: float,
    lateral_friction: float,
    x_icr: float,
) -> SkidSolution:
    """The skid-steer model (module docstring) along full-model states (q (N, nq), v, a (N, nv)).

    The model's first joint is the planar root (velocities 0, 1, 2: world x_F, y_F, phi). ``actuated``: the
    joints with a motor besides the wheels. ``loads`` (N, K): the wheels' normal loads [N];
    ``x_icr``: the ICR along the heading from F [m].
    """
    n, nv = v.shape
    if loads.shape != (n, len(wheels)):
        raise DynamicsError(f"skid-steer: loads of shape {loads.shape} for {n} samples and {len(wheels)} wheels")
    c, s, vx, vy, w = _heading_twist(q, v)
    x_i = np.array([wh.x for wh in wheels])
    y_i = np.array([wh.y for wh in wheels])
    rolling = vx[:, None] - w[:, None] * y_i  # (N, K)
    sliding = vy[:, None] + w[:, None] * x_i
    fx = -rolling_resistance * loads * np.tanh(rolling / V_SMOOTH)  # on the base, heading frame
    fy = -lateral_friction * loads * np.tanh(sliding / V_SMOOTH)
    q_friction = np.zeros((n, nv))
    q_friction[:, 0] = c * fx.sum(1) - s * fy.sum(1)
    q_friction[:, 1] = s * fx.sum(1) + c * fy.sum(1)
    q_friction[:, 2] = (x_i * fy - y_i * fx).sum(1)
    idx = [model.joints[model.getJointId(wh.joint)].idx_v for wh in wheels]
    rows = np.zeros((n, len(wheels) + 1, nv))
    for k, wh in enumerate(wheels):  # longitudinal rolling: v_x - omega y_k - r_k s_k theta_dot_k = 0
        rows[:, k, 0], rows[:, k, 1], rows[:, k, 2] = c, s, -wh.y
        rows[:, k, idx[k]] = -wh.radius * wh.sign
    rows[:, -1, 0], rows[:, -1, 1], rows[:, -1, 2] = -s, c, x_icr  # the ICR row: v_y + x_ICR omega = 0
    joints = (*(wh.joint for wh in wheels), *actuated)
    e = JointActuation(model, joints).matrix(q[0])
    h = batched_rnea(model, q, v, a) - q_friction
    tau, lam, fit = solve_constrained(h, np.broadcast_to(e, (n, *e.shape)), rows, orthogonal_complements(rows))
    wheel_tau = tau[:, : len(wheels)] * np.array([wh.sign for wh in wheels])
    left = y_i > 0
    return SkidSolution(
        tau=tau,
        side_torques=np.stack([wheel_tau[:, left].sum(1), wheel_tau[:, ~left].sum(1)], -1),
        longitudinal=-lam[:, :-1],
        lateral_force=-lam[:, -1],
        loads=loads,
        dissipated=-(fx * rolling + fy * sliding).sum(1),
        rolling=rolling,
        sliding=sliding,
        icr_residual=(rows[:, -1] * v).sum(1),
        fit_residual=fit,
    )


def skid_geometry(model: pin.Model, wheels: Sequence[tuple[str, float]]) -> tuple[list[SkidWheel], float]:
    """The skid wheels of ``model`` at its neutral configuration (F at the world origin, heading x) and the
    ground's height [m]: each wheel's contact lies r below its centre; its axis must be the base's +-y."""
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    out, ground = [], []
    for joint, radius in wheels:
        jid = model.getJointId(joint)
        if jid >= model.njoints or model.joints[jid].nv != 1:
            raise DynamicsError(f"skid-steer: {joint!r} is not a one-velocity wheel joint of the model")
        axis = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.WORLD)[3:, model.joints[jid].idx_v]
        if abs(abs(axis[1]) - 1.0) > 1e-6:
            raise DynamicsError(
                f"skid-steer: wheel {joint!r} turns about {np.round(axis, 4).tolist()}, not the base's y"
            )
        centre = data.oMi[jid].translation
        out.append(SkidWheel(joint, float(centre[0]), float(centre[1]), float(radius), float(np.sign(axis[1]))))
        ground.append(float(centre[2]) - radius)
    return out, min(ground)


def root_link_x(model: pin.Model, root_link: str) -> float:
    """How far ahead of F the URDF's root link's origin lies [m] (0 unless a reference offset moved F)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    return float(data.oMf[model.getFrameId(root_link)].translation[0]) if model.existFrame(root_link) else 0.0


@dataclass(frozen=True, kw_only=True)
class SkidTorqueResult(TorqueResult):
    """A :class:`TorqueResult` of a skid-steered robot, with what the model used and found (``notes``: the
    summary's lines of :func:`skid_summary`).

    ``lam`` is -lambda_ICR (the sideways force the ICR assumption needs, to the left [N]); ``residual`` is
    -(v_y + x_ICR omega) [m/s] (positive to the right, as Eq. (11)'s); ``wheel_rate`` etc. one column per wheel.

    Attributes:
        skid: the model's solution (loads, side torques, traction, dissipation).
        friction: the coefficients used (``friction.given``: those the scenario gave).
        x_icr: the ICR ahead of F [m]; x_icr_com: ahead of the centre of mass at the first sample (Kozlowski
            and Pazderski's x_ICR) [m].
        mass: the robot's mass [kg].
    """

    skid: SkidSolution
    friction: SkidFriction
    x_icr: float
    x_icr_com: float
    mass: float


def skid_torques(robot: Robot, motion: Motion) -> SkidTorqueResult:
    """The skid-steer model (module docstring) for a robot loaded with ``base="skid_steer"``.

    Coefficients and x_ICR from ``robot.skid`` (:class:`mobman.robot.skid_friction.SkidFriction`; its
    defaults when the robot has none). The wheel torques are each wheel's (its joint's sign), the side's two
    or more wheels sharing by the minimum-norm rule; joint friction and couplings as for every robot
    (:func:`mobman.dynamics.inverse.transmission`).
    """
    friction = robot.skid or SkidFriction()
    passive = [w.joint for w in robot.base.wheels if not w.powered] if robot.base is not None else []
    if passive:
        raise DynamicsError(f"skid-steer: every wheel needs a motor, and {', '.join(passive)} has none (no "
                            "<transmission> names it): the model drives each side through all its wheels")  # fmt: skip
    wheels, ground_z = skid_geometry(robot.model, [(w.joint, w.radius) for w in robot.wheels])
    xs = [w.x for w in wheels]
    if robot.skid is not None:  # loaded as skid_steer: F lies -x_ICR ahead of the ICR (with_skid)
        x_icr = -robot.reference_offset
    elif friction.x_icr is None:  # a Robot built by hand: the middle of the wheelbase
        x_icr = float(np.mean(xs))
    else:
        x_icr = root_link_x(robot.model, robot.root_link) + friction.x_icr
    if not min(xs) < x_icr < max(xs):
        raise DynamicsError(f"skid-steer: x_icr puts the ICR {x_icr:.4g} m ahead of F, outside the wheelbase "
                            f"[{min(xs):.4g}, {max(xs):.4g}] m")  # fmt: skip
    root = (motion.q[:, :3], motion.q_dot[:, :3], motion.q_ddot[:, :3])
    rate, acc, angle = skid_wheel_states(wheels, motion.t, *root)
    q, v, a = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, angle, rate, acc)
    contacts = np.array([[w.x, w.y] for w in wheels])
    loads = ground_loads(robot.model, q, v, a, contacts, ground_z)
    sol = skid_solution(robot.model, wheels, robot.driven_joints, q, v, a, loads, friction.rolling_resistance,
                        friction.lateral_friction, x_icr)  # fmt: skip
    data = robot.model.createData()
    com = pin.centerOfMass(robot.model, data, q[0])
    c, s = np.cos(q[0, 2]), np.sin(q[0, 2])
    x_com = c * (com[0] - q[0, 0]) + s * (com[1] - q[0, 1])
    solution = InverseDynamics(sol.tau, sol.lateral_force[:, None], sol.fit_residual, np.abs(sol.icr_residual))
    common = _result(robot, motion, solution, sol.lateral_force, (rate, acc, angle))  # efforts through transmission
    values = {f.name: getattr(common, f.name) for f in fields(TorqueResult)}
    values["residual"] = -sol.icr_residual  # Eq. (11)'s, with the ICR for the axle midpoint
    result = SkidTorqueResult(**values, skid=sol, friction=friction, x_icr=x_icr, x_icr_com=float(x_icr - x_com),
                              mass=float(data.mass[0]))  # fmt: skip
    return replace(result, notes=tuple(skid_summary(result)))


LIMITS = ("flat ground; Coulomb friction, one coefficient per direction, independent of speed; no longitudinal "
          "slip; x_ICR constant (it moves with the turn rate and the loads in reality)")  # fmt: skip


def _along(x: float) -> str:
    return f"{abs(x):.4g} m {'ahead of' if x >= 0 else 'behind'}"


def skid_summary(result: SkidTorqueResult) -> list[str]:
    """The summary's lines for a skid-steered robot: the model, its coefficients, what it found, its limits."""
    f, sol, t = result.friction, result.skid, result.motion.t

    def coefficient(key: str, symbol: str, value: float) -> str:
        return f"{symbol} = {value:g}" + ("" if key in f.given else " (default)")

    side = np.abs(sol.side_torques)
    i, k = np.unravel_index(int(np.argmax(side)), side.shape)
    j = int(np.argmax(np.abs(sol.lateral_force)))
    weight = f.lateral_friction * result.mass * float(np.linalg.norm(result.robot.model.gravity.linear))
    return [
        "base: skid-steer, the model of Kozlowski and Pazderski (2004): ICR kinematics, rolling resistance "
        f"{coefficient('rolling_resistance', 'f_r', f.rolling_resistance)}, lateral (sliding) friction "
        f"{coefficient('lateral_friction', 'mu_lat', f.lateral_friction)}; ICR {_along(result.x_icr)} F "
        f"({_along(result.x_icr_com)} the centre of mass"
        + ("" if "x_icr" in f.given else ", default: the middle of the wheelbase")
        + "); normal loads from the "
        "ground reaction (centre of pressure at the ZMP, minimum-norm rule)",
        f"skid-steer: the largest side torque is {side[i, k]:.4g} N m ({('left', 'right')[k]}, t={t[i]:.2f} s); "
        f"friction takes up to {np.max(sol.dissipated):.4g} W",
        f"skid-steer: the ICR assumption needs a sideways force up to {abs(sol.lateral_force[j]):.4g} N "
        f"(t={t[j]:.2f} s), {abs(sol.lateral_force[j]) / weight:.1%} of mu_lat m g: where it is large the ICR "
        "would move",
        f"skid-steer model limits: {LIMITS}",
    ]
