"""What a real controller does: feed-forward torques plus joint-space PD about the planned motion.

Each actuator i (left wheel, right wheel, then the arm joints; on another base its motors: wheel spins and
steering joints, then the arm joints) gets

    tau_i = tau_ff,i(t) + kp_i (p_ref,i(t) - p_i) + kd_i (v_ref,i(t) - v_i),

with p the wheel angles and arm joint positions, v their rates. The
reference is the planned motion of a result file, interpolated between
samples by cubic Hermite pieces through the file's exact derivatives: arm
positions through (position, velocity), rates through (velocity,
acceleration); a wheel's angle is the exact integral of its rate's
interpolant from the file's first angle (so angle and rate agree).

Gains (:func:`scaled_gains`): one pair (KP [1/s^2], KD [1/s]) for every
actuator, scaled by the actuator's effective inertia m_i = 1 / [(S^T M S)^-1]_ii at the start
(the inertia it feels when every other actuator is free: the platform's
mass reflected through a wheel, the links beyond a joint): kp_i = KP m_i
[N m/rad or N/m], kd_i = KD m_i [N m s/rad or N s/m]. Each actuator alone
then closes a loop of natural frequency sqrt(KP) [rad/s] and damping ratio
KD / (2 sqrt(KP)), whether it drives a 66 kg platform or a 0.1 kg wrist
(one SI pair for all would be stiff for the wrist and soft for the wheels);
the coupled loop's fastest mode stays within a few times sqrt(KP)
(TIAGo at the arc's start: 29 rad/s for KP = 400, where scaling by the
diagonal of S^T M S would give 63).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import RollingWheelConstraint, coupled_basis, partitioned_basis
from mobman.errors import SimulationError
from mobman.files.results import Layout
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]


class Reference:
    """Planned actuator positions and rates of a result file as functions of time.

    Args:
        columns: the file's columns; needs the arm coordinates with ``_dot`` and
            ``_ddot``, ``theta_l_dot``, ``theta_r_dot``; uses ``theta_l``,
            ``theta_r`` (first angles) and ``theta_l_ddot``, ``theta_r_ddot`` when present. On another base
            the motors' columns alike (``<joint>``, ``<joint>_dot``, ``<joint>_ddot``: :func:`motor_stems`).
    """

    def __init__(self, columns: Mapping[str, Arr], layout: Layout) -> None:
        from scipy.interpolate import CubicHermiteSpline, CubicSpline, PPoly

        t = np.asarray(columns["t"], dtype=float)
        self.t0, self.t1 = float(t[0]), float(t[-1])
        motors = motor_stems(layout)
        rates = np.column_stack([columns[f"{m}_dot"] for m in motors])
        if all(f"{m}_ddot" in columns for m in motors):
            acc = np.column_stack([columns[f"{m}_ddot"] for m in motors])
            wheel_rate = CubicHermiteSpline(t, rates, acc)
        else:
            wheel_rate = CubicSpline(t, rates) if len(t) >= 4 else CubicHermiteSpline(t, rates, np.zeros_like(rates))
        first = np.array([float(columns[c][0]) if c in columns else 0.0 for c in motors])
        angle = wheel_rate.antiderivative()  # quartic pieces, zero at t[0]
        angle.c[-1] += first  # the constant terms: the angle starts at the file's first angle
        pieces = [angle.c, _quartic(wheel_rate.c)]
        if layout.arm:
            pos = np.column_stack([columns[a] for a in layout.arm])
            vel = np.column_stack([columns[f"{a}_dot"] for a in layout.arm])
            acc = np.column_stack([columns[f"{a}_ddot"] for a in layout.arm])
            pieces[1:1] = [_quartic(CubicHermiteSpline(t, pos, vel).c)]
            pieces.append(_quartic(CubicHermiteSpline(t, vel, acc).c))
        # One piecewise polynomial for every value: [wheel angles, arm positions, wheel rates, arm rates].
        self._poly = PPoly(np.concatenate(pieces, axis=2), t, extrapolate=False)
        self._m = len(motors) + len(layout.arm)

    def at(self, time: float) -> tuple[Arr, Arr]:
        """Planned (positions, rates) of every actuator at ``time`` [s] (held at the ends of the file)."""
        values = self._poly(min(max(time, self.t0), self.t1))
        return values[: self._m], values[self._m :]


def motor_stems(layout: Layout) -> tuple[str, ...]:
    """The column stems of the base's motors: ``theta_l``, ``theta_r`` on a differential drive, else the joints."""
    return layout.motors if layout.base else ("theta_l", "theta_r")


def _quartic(c: Arr) -> Arr:
    """Cubic PPoly coefficients (4, n, k) padded to quartic (5, n, k) (highest degree first)."""
    return np.concatenate([np.zeros((1, *c.shape[1:])), c], axis=0)


@dataclass(frozen=True)
class Tracking:
    """Joint-space PD about a reference, per actuator.

    Attributes:
        kp: (m,) stiffness [N m/rad or N/m]; kd: (m,) damping [N m s/rad or N s/m].
        reference: the planned motion.
    """

    kp: Arr
    kd: Arr
    reference: Reference

    def __call__(self, time: float, positions: Arr, rates: Arr) -> Arr:
        """Feedback effort [N m or N] at ``time`` for the actuator state (positions, rates)."""
        p_ref, v_ref = self.reference.at(time)
        return self.kp * (p_ref - positions) + self.kd * (v_ref - rates)


def actuator_inertias(robot: Robot, q: Arr) -> Arr:
    """Effective inertia 1 / [(S^T M S)^-1]_ii of each actuator at full configuration ``q`` [kg m^2 or kg]."""
    model = robot.model
    data = model.createData()
    if not robot.is_differential:
        return _base_inertias(robot, q)
    joints = (robot.wheels[0].joint, robot.wheels[1].joint, *robot.driven_joints)
    independent = np.array([model.joints[model.getJointId(n)].idx_v for n in joints])
    s = partitioned_basis(RollingWheelConstraint(model, robot.wheels).matrix(q), independent)
    s = coupled_basis(s, robot.coupling_matrix())  # followers move with their leaders
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    return 1.0 / np.diag(np.linalg.inv(s.T @ m @ s))


def _base_inertias(robot: Robot, q: Arr) -> Arr:
    """Another base: the actuators' rates are G nu (G: the rows of S(q) of their joints, nu the free motions of
    :mod:`mobman.simulation.base_forward`), so actuator i alone feels 1 / [G (S^T M S)^-1 G^T]_ii (the same as
    above when S's columns are the actuators': G = I); a redundant motor shares its motion with the others."""
    from mobman.simulation.base_forward import BaseDynamics
    from mobman.simulation.forward import SimulationOptions

    zeros = np.zeros(len(robot.actuators))
    dyn = BaseDynamics(robot, q, np.zeros(len(robot.base_joints)), np.zeros(len(robot.arm_joints)),
                       lambda _t: zeros, None, SimulationOptions())  # fmt: skip
    s, _ = dyn.basis(q, dyn.constraint.matrix(q))
    g = s[np.concatenate([dyn.motor_v, dyn.arm_act_v])]
    m = pin.crba(robot.model, dyn.data, q)
    m = np.triu(m) + np.triu(m, 1).T
    felt = np.einsum("ij,jk,ik->i", g, np.linalg.inv(s.T @ m @ s), g)
    return np.where(felt > 1e-12, 1.0 / np.maximum(felt, 1e-12), 0.0)  # a motor that moves nothing: no gain


def scaled_gains(robot: Robot, q: Arr, kp: float, kd: float) -> tuple[Arr, Arr]:
    """Per-actuator SI gains from one pair KP [1/s^2], KD [1/s] scaled by each actuator's inertia at ``q``."""
    for name, value in (("KP", kp), ("KD", kd)):
        if not (np.isfinite(value) and value >= 0):
            raise SimulationError(f"tracking gain {name}={value!r} must be finite and not negative")
    if kp == 0 and kd == 0:  # it would be the open-loop replay, said to be tracked
        raise SimulationError("tracking gains KP=0, KD=0 close no loop: leave --track out for the open-loop replay")
    inertia = actuator_inertias(robot, q)
    return kp * inertia, kd * inertia
