"""A geometric path q(s) and the coefficients of Eq. (14) along it.

A scenario's motion is taken as the path, with its own time as the path
parameter: s = t of the original motion, so that q_s = q_dot and q_ss =
q_ddot of that motion (exact derivatives from the trajectories'
definitions). Any time law s(t) then gives

    q_dot = q_s s',   q_ddot = q_s s'' + q_ss s'^2,

and with h = M q_ddot + V(q, q_dot) of Eq. (14) linear in (s'', s'^2) for
fixed q, the actuator efforts and the multiplier of the orthogonal-complement
solve are too:

    tau(s) = a(s) s'' + b(s) s'^2 + c(s),

with c = tau(q, 0, 0) (gravity), a = tau(q, 0, q_s) - c and
b = tau(q, q_s, q_ss) - c: three states per point, solved as one stack. The
wheel rates scale with s' (theta_dot = w(s) s'), as do the arm joint speeds.

Every ideal base (mecanum, steered, caster; :mod:`mobman.dynamics.bases`) keeps this form, because its own
joints are functions of the path's geometry for s' > 0 (Campion, Bastin and d'Andrea-Novel, 1996: every
wheel's rows A(q) v = 0 are linear and homogeneous in v):

- a steered wheel's angle beta points its axle at the instantaneous centre of rotation, i.e. across the
  velocity v_P of its steering point P; v_P = v_P,s s' has the direction of v_P,s for s' > 0, so beta(s);
- an off-centred caster's swivel follows s beta_dot = a(beta) . v_P / d - phi_dot (its sideways row), linear
  and homogeneous in the velocities: with d/dt = s' d/ds it becomes d beta / ds = s (a(beta) . v_P,s / d -
  phi_s), an ODE in s alone from the same initial angle, so beta(t) = beta(s(t));
- the wheel spins (and the rest of the base's joints) solve A_u v_u = -A_k v_k, linear in the velocities:
  v_u = v_u,s s'.

So the base's joint velocities are V_s s' and their accelerations V_s s'' + V_ss s'^2, with V_s, V_ss the
base kinematics of the path taken as a motion in s (:func:`mobman.dynamics.bases.base_kinematics`), and the
minimum-norm efforts (a pseudo-inverse, linear in h) and the multipliers of every wheel's rows stay affine
in (s'', s'^2). A steered wheel's V_ss is exact where the path's platform gives its jerk (polynomial,
soft-motion and per-axis platforms: the path in s carries it, as ``torques()`` takes it), else a finite
difference of its exact V_s. The base's angles along the path (``wheel_angle``, with V_s as
``base_rate``) give the retimed motion's (:meth:`PathCoefficients.base_angle_at`).
A skid-steer base is refused: its Coulomb friction, proportional to loads that themselves depend on
(s'', s'^2) and signed by the sliding velocity, is not affine in them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import (
    Actuation,
    JointActuation,
    PfaffianConstraint,
    RollingWheelConstraint,
    solve_constrained,
)
from constraints.inverse import batched_rnea
from mobman.dynamics.inverse import paper_formulation, wheels_have_inertia
from mobman.files.scenario import Scenario
from mobman.motion import Motion, check_times
from mobman.robot.kinematics import wheel_accelerations, wheel_rates
from mobman.robot.robot import Robot
from mobman.trajectories import PolynomialTrajectory, SoftMotion, WaypointPath

Arr = NDArray[np.float64]


@dataclass(frozen=True)
class GeometricPath:
    """q(s) for s in [0, length] [s]: ``sample(s)`` returns a Motion whose t is s.

    The Motion's q_dot, q_ddot and joint_jerk are q_s, q_ss and q_sss of the
    arm joints (the original motion's derivatives when s is its time).
    ``breakpoints`` are the s where q_sss jumps (q_ss has a corner, and so
    have the efforts): the retiming puts grid points there.
    """

    sample: Callable[[Arr], Motion]
    length: float
    breakpoints: tuple[float, ...] = ()

    @staticmethod
    def of_scenario(scenario: Scenario) -> GeometricPath:
        """The scenario's motion as a path, s = its time, over [0, duration] [s].

        Breakpoints: the soft-motion segment switches, a polynomial's ends, the waypoint knots.
        The motion is checked for consistency once, on the scenario's own time grid
        (:func:`mobman.motion.check_consistency`); samples at other points are not re-checked.
        """
        scenario.motion()  # the consistency check, on the scenario's grid

        def sample(s: Arr) -> Motion:
            return dataclasses.replace(scenario, t=check_times(s)).motion(check=False)

        length = float(scenario.t[-1])
        times: list[float] = []
        for part in scenario.joints:
            if isinstance(part, SoftMotion):
                times.extend(np.cumsum(part.segment_durations, axis=1).ravel().tolist())
            elif isinstance(part, PolynomialTrajectory):
                times.extend([part.t0, part.tf])
        inner = getattr(scenario.platform, "path", None)
        if isinstance(inner, WaypointPath):
            times.extend(float(x) for x in inner.splines[0].x)
        inside = sorted({t for t in times if 1e-9 * length < t < length * (1 - 1e-9)})
        return GeometricPath(sample, length, tuple(inside))

    def grid(self, points: int) -> Arr:
        """``points`` uniform points over [0, length] with the breakpoints in place of their nearest neighbours."""
        s = np.linspace(0.0, self.length, points)
        if not self.breakpoints:
            return s
        ds = self.length / (points - 1)
        bps = np.asarray(self.breakpoints)
        near = np.min(np.abs(s[:, None] - bps[None, :]), axis=1) < 0.3 * ds
        near[[0, -1]] = False
        return np.unique(np.concatenate([s[~near], bps]))


@dataclass(frozen=True)
class PathCoefficients:
    """tau = a s'' + b s'^2 + c and speed = w s' at path points s.

    Attributes:
        s: (N,) path points [s].
        a, b, c: (N, m + 1): the actuators of ``robot.actuators`` then the
            lateral force lambda of Eq. (14) [N m or N; lambda in N].
        w: (N, m) actuator speed per unit s' (wheel rates, then arm joints) [rad/s or m/s].
        wheel_angle: (N, 2) wheel angles along the path [rad] (they enter formulation (b) only); on another
            base (N, len(robot.base_joints)): the base's joints (wheels, then steering joints).
        path: the path samples at s (q, q_s, q_ss, arm q_sss).
        lam: on a base that is not a differential drive, (a, b, c) of the multipliers of every wheel's rows
            (:class:`constraints.RollingWheelConstraint`), each (N, k) [N]; None on a differential drive.
        states: on such a base, the full model's states (q, v, a), each stacked for the c, a + c and b + c
            states (3 N rows) that the coefficients come from; None on a differential drive.
        base_rate: on such a base, (N, len(robot.base_joints)) d/ds of ``wheel_angle`` (V_s) [rad/s]; None on a
            differential drive.
    """

    s: Arr
    a: Arr
    b: Arr
    c: Arr
    w: Arr
    wheel_angle: Arr
    path: Motion
    lam: tuple[Arr, Arr, Arr] | None = None
    states: tuple[Arr, Arr, Arr] | None = None
    base_rate: Arr | None = None

    def base_angle_at(self, s: Arr) -> Arr | None:
        """The base's joint angles at path points ``s`` [rad] (None on a differential drive): the cubic Hermite
        interpolant of ``wheel_angle`` with its exact slopes ``base_rate`` (error of order ds^4, ds the spacing
        of ``self.s``). They are functions of s alone (module docstring), so a retimed motion's base angles are
        these at s(t): its samples in time give a caster's swivel or a still steering point's angle less well
        (the law's s'' jumps between them)."""
        if self.base_rate is None:
            return None
        from scipy.interpolate import CubicHermiteSpline

        spline = CubicHermiteSpline(self.s, self.wheel_angle, self.base_rate)
        return np.asarray(spline(np.clip(s, self.s[0], self.s[-1])), dtype=float)


def _rnea(model: pin.Model, q: Arr, v: Arr, a: Arr) -> Arr:
    data = model.createData()
    h = np.empty((len(q), model.nv))
    for i in range(len(q)):
        h[i] = pin.rnea(model, data, q[i], v[i], a[i])
    return h


def _sideways(robot: Robot, phi: Arr, lam: Arr) -> Arr:
    """The sideways no-slip force of formulation (b), as in :func:`mobman.dynamics.inverse.torques`."""
    normal = np.stack([-np.sin(phi), np.cos(phi)], -1)
    return np.asarray(-sum(np.sum(lam[:, 2 * i : 2 * i + 2] * normal, axis=1) for i in range(len(robot.wheels))),
                      dtype=float)  # fmt: skip


def path_coefficients(robot: Robot, path: Motion, angle_start: Arr | None = None) -> PathCoefficients:
    """a, b, c and w at every sample of ``path`` (its t is s; its derivatives are q_s, q_ss).

    Formulation (a) for massless wheels, (b) otherwise, as :func:`mobman.dynamics.inverse.torques`, couplings
    included; the joints' damping and friction are not (d v is linear in s', outside this form).
    The wheel angles are ``angle_start`` [rad] (default 0) plus the trapezoidal integral of the rates over s.
    """
    if not robot.is_differential:
        return base_coefficients(robot, path)
    q, qs, qss = path.q, path.q_dot, path.q_ddot
    n = len(q)
    zero = np.zeros_like(qs)
    r, track = robot.wheels[0].radius, robot.track
    phi = q[:, 2]
    w = np.hstack([wheel_rates(phi, qs[:, :3], r=r, b=track), qs[:, 3:]])
    states = [(zero, zero), (zero, qs), (qs, qss)]  # c, a + c, b + c
    rate = w[:, :2]
    steps = 0.5 * (rate[1:] + rate[:-1]) * np.diff(path.t)[:, None]
    angle = np.vstack([np.zeros((1, 2)), np.cumsum(steps, 0)]) + (0.0 if angle_start is None else angle_start)
    constraint: PfaffianConstraint
    actuation: Actuation
    if not wheels_have_inertia(robot):
        constraint, actuation = paper_formulation(robot)
        model = robot.reduced_model
        qq = robot.reduced_configurations(q)
        h = np.vstack([_rnea(model, *robot.reduced_state(q, v, acc)) for v, acc in states])
    else:
        constraint = RollingWheelConstraint(robot.model, robot.wheels)
        actuation = JointActuation(robot.model, (robot.wheels[0].joint, robot.wheels[1].joint, *robot.driven_joints))
        model = robot.model
        h_parts = []
        for v, acc in states:
            wr = wheel_rates(phi, v[:, :3], r=r, b=track)
            wa = wheel_accelerations(phi, v[:, :3], acc[:, :3], r=r, b=track)
            qq, vf, af = robot.full_state(q, v, acc, angle, wr, wa)
            h_parts.append(_rnea(model, qq, vf, af))
        h = np.vstack(h_parts)
    mats = constraint.matrices(qq)
    spaces = constraint.null_spaces(qq, mats)
    e = actuation.matrices(qq)
    tau, lam, _ = solve_constrained(h, *(np.concatenate([x, x, x]) for x in (np.asarray(e), mats, spaces)))
    tau = tau @ robot.coupling_matrix()  # Eq. (T1): a leader carries its followers' efforts
    lateral = lam[:, 0] if lam.shape[1] == 1 else _sideways(robot, np.concatenate([phi, phi, phi]), lam)
    eff = np.hstack([tau, lateral[:, None]])
    c, ac, bc = eff[:n], eff[n : 2 * n], eff[2 * n :]
    return PathCoefficients(path.t, ac - c, bc - c, c, w, angle, path)


SKID_STEER_REFUSAL = (
    "retime does not support skid_steer bases: their Coulomb friction (proportional to normal loads that depend "
    "on s'' and s'^2, signed by the sliding speed) is not affine in (s'', s'^2), which the time-optimal law needs"
)


def refuse_skid_steer(robot: Robot) -> None:
    """A one-line RetimeError on a skid-steered base (:data:`SKID_STEER_REFUSAL`), or on redundant motors sharing
    by the least peak (a linear programme per state: not affine in (s'', s'^2) either)."""
    from mobman.retime.reachability import RetimeError

    if robot.base_kind == "skid_steer":
        raise RetimeError(SKID_STEER_REFUSAL)
    if robot.redundancy == "minimum_peak":  # (only a base with redundant motors can have it: with_redundancy)
        raise RetimeError(
            "retime needs torques affine in (s'', s'^2): redundancy = 'minimum_peak' solves a linear programme per "
            "state, which is not; retime with the minimum-norm torques (redundancy = 'minimum_norm')"
        )


def base_coefficients(robot: Robot, path: Motion) -> PathCoefficients:
    """a, b, c, w and the multipliers' coefficients on an ideal base that is not a differential drive (module
    docstring): the base kinematics of the path in s, then Eq. (14) on the full model for the three states."""
    from mobman.dynamics.bases import base_kinematics

    refuse_skid_steer(robot)
    kin = base_kinematics(robot, path)
    q, qs, qss = path.q, path.q_dot, path.q_ddot
    n = len(q)
    zero = np.zeros_like(qs)
    zero_base = np.zeros_like(kin.rate)
    states = [(zero, zero, zero_base, zero_base), (zero, qs, zero_base, kin.rate), (qs, qss, kin.rate, kin.acc)]
    full = [robot.full_state(q, v, acc, kin.angle, rate, base_acc) for v, acc, rate, base_acc in states]
    qq, vv, aa = (np.concatenate([f[k] for f in full]) for k in range(3))
    constraint = RollingWheelConstraint(robot.model, list(robot.wheels))
    actuation = JointActuation(robot.model, (*robot.base_actuators, *robot.driven_joints))
    h = batched_rnea(robot.model, qq, vv, aa)
    mats = constraint.matrices(qq)
    tau, lam, _ = solve_constrained(h, actuation.matrices(qq), mats, constraint.null_spaces(qq, mats))
    tau = tau @ robot.coupling_matrix()
    root = robot.model.joints[robot.model.getJointId("root_joint")].idx_v
    force = -(np.swapaxes(mats, 1, 2) @ lam[..., None])[:, root : root + 2, 0]  # the ground's, world (x, y)
    phi = np.concatenate([q[:, 2]] * 3)
    lateral = -np.sin(phi) * force[:, 0] + np.cos(phi) * force[:, 1]  # across the platform, as torques()' lam
    eff = np.hstack([tau, lateral[:, None]])
    c, ac, bc = eff[:n], eff[n : 2 * n], eff[2 * n :]
    lc, la, lb = lam[:n], lam[n : 2 * n], lam[2 * n :]
    motors = kin.rate[:, [kin.joints.index(m) for m in robot.base_actuators]]
    w = np.hstack([motors, qs[:, 3:]])  # robot.actuators: the base's motors, then the arm joints
    return PathCoefficients(path.t, ac - c, bc - c, c, w, kin.angle, path, (la - lc, lb - lc, lc), (qq, vv, aa),
                            kin.rate)  # fmt: skip
