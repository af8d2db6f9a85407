"""Skid-steered bases: the model of Kozlowski and Pazderski (2004), not ideal rolling.

Four fixed wheels on two axles cannot turn without sliding sideways (their
degree of mobility is 1: :mod:`constraints.mobility`), so the rolling
constraints of the other bases would refuse every turn. A skid-steered base
turns because its wheels slide, and its motors work against friction. The
model of K. Kozlowski and D. Pazderski, "Modeling and control of a 4-wheel
skid-steering mobile robot", Int. J. Appl. Math. Comput. Sci. 14(4), 2004:

- Kinematics. Body frame at the centre of mass (x forward, y left), twist
  (v_x, v_y, omega). The instantaneous centre of rotation lies at a fixed
  longitudinal distance x_ICR from the centre of mass: v_y + x_ICR omega = 0
  (their nonholonomic constraint, x_ICR a parameter of the base, within its
  wheelbase). The wheels of a side turn together without longitudinal slip:
  theta_dot_L = (v_x - c omega) / r, theta_dot_R = (v_x + c omega) / r, c the
  half track.
- Forces at wheel i (position (x_i, y_i), normal load N_i): rolling
  resistance f_r N_i sgn(v_x,i) against its longitudinal velocity
  v_x,i = v_x - omega y_i, and lateral (Coulomb) friction mu N_i sgn(v_y,i)
  against its sideways velocity v_y,i = v_y + omega x_i. sgn is smoothed,
  tanh(v / V_SMOOTH), so that a wheel at rest carries no jump.
- Dynamics, with mobman's sign of multipliers (M a + V = E tau - A^T lambda,
  A = (0, 1, x_ICR) over (v_x, v_y, omega), so -lambda is the ground's
  lateral force acting at x_ICR):
  m (v_x_dot - omega v_y) + R_x = (tau_L + tau_R) / r,
  m (v_y_dot + omega v_x) + F_y = -lambda,
  I omega_dot + M_z = c (tau_R - tau_L) / r - x_ICR lambda,
  with R_x, F_y, M_z the sums of the resistances and their moment about z,
  tau_L and tau_R each side's total wheel torque. The first and third
  equation give the two side torques.

Limits of the model, said where it is used: flat ground, normal loads
constant along the motion (statics by default), one friction coefficient per
direction, no longitudinal slip, x_ICR constant (in reality it moves with
the turn rate and the loads).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import DynamicsError

Arr = NDArray[np.float64]

V_SMOOTH = 1e-3
"""Velocity [m/s] below which a wheel's friction sign is smoothed: sgn(v) ~ tanh(v / V_SMOOTH)."""
GRAVITY = 9.81
"""[m/s^2]"""


@dataclass(frozen=True)
class SkidSteerBase:
    """A skid-steered base in the model of Kozlowski and Pazderski (module docstring).

    Attributes:
        mass: the whole robot's mass m [kg].
        yaw_inertia: its moment of inertia about the vertical through the centre of mass I [kg m^2].
        radius: wheel radius r [m].
        wheels: (x_i, y_i) of every wheel's contact in the body frame at the centre of mass [m]; y > 0 is the
            left side.
        loads: the normal load N_i of each wheel [N].
        rolling_resistance: f_r [-]; lateral_friction: mu [-].
        x_icr: the instantaneous centre of rotation's longitudinal position x_ICR [m].
    """

    mass: float
    yaw_inertia: float
    radius: float
    wheels: tuple[tuple[float, float], ...]
    loads: tuple[float, ...]
    rolling_resistance: float
    lateral_friction: float
    x_icr: float = 0.0

    def __post_init__(self) -> None:
        values = {"mass": self.mass, "yaw_inertia": self.yaw_inertia, "radius": self.radius,
                  "rolling_resistance": self.rolling_resistance, "lateral_friction": self.lateral_friction}  # fmt: skip
        for name, value in values.items():
            if not (np.isfinite(value) and value > 0 or (name == "rolling_resistance" and value == 0)):
                raise DynamicsError(f"skid-steer base: {name} must be positive and finite, got {value!r}")
        if len(self.wheels) != len(self.loads) or not self.wheels:
            raise DynamicsError(f"skid-steer base: {len(self.wheels)} wheels and {len(self.loads)} loads")
        sides = {np.sign(y) for _, y in self.wheels}
        if sides != {-1.0, 1.0}:
            raise DynamicsError("skid-steer base: it needs wheels on both sides (y > 0 left, y < 0 right)")
        xs = [x for x, _ in self.wheels]
        if not (np.isfinite(self.x_icr) and min(xs) < self.x_icr < max(xs)):
            raise DynamicsError(f"skid-steer base: x_icr = {self.x_icr!r} m must lie within the wheelbase {xs}")
        if any(not (np.isfinite(n) and n >= 0) for n in self.loads):
            raise DynamicsError(f"skid-steer base: normal loads must be finite and non-negative, got {self.loads}")

    @property
    def half_track(self) -> float:
        """c: the mean |y_i| of the wheels [m]."""
        return float(np.mean([abs(y) for _, y in self.wheels]))

    @staticmethod
    def static_loads(mass: float, wheels: Sequence[tuple[float, float]]) -> tuple[float, ...]:
        """Normal loads [N] of four wheels on two axles carrying m g at the centre of mass (the lever rule)."""
        xs = sorted({x for x, _ in wheels})
        if len(xs) != 2 or len(wheels) != 4:
            raise DynamicsError(f"static loads need four wheels on two axles, got wheels at x = {xs}")
        rear, front = xs
        share = {front: -rear / (front - rear), rear: front / (front - rear)}  # moments about the centre of mass
        return tuple(mass * GRAVITY * share[x] / 2 for x, _ in wheels)


@dataclass(frozen=True)
class SkidSteerTorques:
    """What the two sides' motors deliver along a motion (each side's total wheel torque).

    Attributes:
        tau_left, tau_right: (N,) side torques [N m]; theta_dot_left, theta_dot_right: (N,) their wheels' rates
        [rad/s]; lateral_force: (N,) lambda: -lambda is the ground's lateral force at x_ICR that keeps the
        ICR in place [N]; dissipated: (N,) the power friction takes [W].
    """

    tau_left: Arr
    tau_right: Arr
    theta_dot_left: Arr
    theta_dot_right: Arr
    lateral_force: Arr
    dissipated: Arr


def _sign(v: Arr) -> Arr:
    return np.tanh(v / V_SMOOTH)


def skid_steer_torques(
    base: SkidSteerBase, v_x: ArrayLike, omega: ArrayLike, v_x_dot: ArrayLike, omega_dot: ArrayLike
) -> SkidSteerTorques:
    """The side torques that drive the body twist (v_x [m/s], omega [rad/s]) and its rates, sample by sample.

    The sideways velocity follows from the ICR: v_y = -x_ICR omega.
    """
    vx, w, vxd, wd = (np.atleast_1d(np.asarray(x, dtype=float)) for x in (v_x, omega, v_x_dot, omega_dot))
    if not (vx.shape == w.shape == vxd.shape == wd.shape) or not all(np.all(np.isfinite(x)) for x in (vx, w, vxd, wd)):
        raise DynamicsError("skid-steer torques: v_x, omega and their rates must be finite arrays of one shape")
    b, r, c = base, base.radius, base.half_track
    vy, vyd = -b.x_icr * w, -b.x_icr * wd
    x_i = np.array([x for x, _ in b.wheels])[:, None]
    y_i = np.array([y for _, y in b.wheels])[:, None]
    n_i = np.array(b.loads)[:, None]
    vx_i, vy_i = vx - w * y_i, vy + w * x_i
    rolling = b.rolling_resistance * n_i * _sign(vx_i)  # (wheels, N): resistance along +x
    lateral = b.lateral_friction * n_i * _sign(vy_i)  # resistance along +y
    r_x, f_y = rolling.sum(axis=0), lateral.sum(axis=0)
    m_z = (x_i * lateral - y_i * rolling).sum(axis=0)
    lam = -(b.mass * (vyd + w * vx) + f_y)
    total = r * (b.mass * (vxd - w * vy) + r_x)  # tau_L + tau_R
    difference = r / c * (b.yaw_inertia * wd + m_z + b.x_icr * lam)  # tau_R - tau_L
    dissipated = (rolling * vx_i + lateral * vy_i).sum(axis=0)
    return SkidSteerTorques(
        tau_left=(total - difference) / 2,
        tau_right=(total + difference) / 2,
        theta_dot_left=(vx - c * w) / r,
        theta_dot_right=(vx + c * w) / r,
        lateral_force=lam,
        dissipated=dissipated,
    )
