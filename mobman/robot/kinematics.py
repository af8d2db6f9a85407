"""The paper's kinematics: wheel rates, platform and end-effector velocities.

All functions take stacked values (leading axis: samples) or scalars, and
the geometry as keyword arguments in metres: r (wheel radius), b (track),
l_G (G to F), l_1, l_2 (link lengths).

Eq. (2) as printed lacks a factor r in its second row; the corrected form
is used (see ``shared/paper/NOTES.md``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import SingularKinematicsError

SINGULAR_L_G = 1e-9
"""|l_G| below this [m] makes Eq. (3) singular."""


def platform_velocity(phi: ArrayLike, wheel_rates: ArrayLike, *, r: float, b: float, l_G: float) -> NDArray[np.float64]:
    """Eq. (2): [x_F_dot, y_F_dot, phi_dot] from [theta_l_dot, theta_r_dot] [rad/s].

    Returns shape (..., 3) [m/s, m/s, rad/s].
    """
    phi = np.asarray(phi, dtype=float)
    rates = np.asarray(wheel_rates, dtype=float)
    wl, wr = rates[..., 0], rates[..., 1]
    c, s = np.cos(phi), np.sin(phi)
    k = l_G * r / b
    x = (r / 2 * c + k * s) * wl + (r / 2 * c - k * s) * wr
    y = (r / 2 * s - k * c) * wl + (r / 2 * s + k * c) * wr
    phid = r / b * (wr - wl)
    return np.stack([x, y, phid], axis=-1)


def wheel_rates_from_point_velocity(
    phi: ArrayLike, point_velocity: ArrayLike, *, r: float, b: float, l_G: float
) -> NDArray[np.float64]:
    """Eq. (3) inverted: [theta_l_dot, theta_r_dot] [rad/s] from [x_F_dot, y_F_dot] [m/s].

    The 2x2 matrix of Eq. (3) has determinant r^2 l_G / b: with F on the
    wheel axle (l_G = 0) the sideways velocity of F cannot be commanded and
    this raises :class:`SingularKinematicsError`.
    """
    if abs(l_G) < SINGULAR_L_G:
        raise SingularKinematicsError(
            f"platform kinematics are singular: l_G={l_G} m puts the reference point on the wheel axle "
            "(Eq. (3) has determinant r^2 l_G / b); mount the arm away from the axle"
        )
    phi = np.asarray(phi, dtype=float)
    vel = np.asarray(point_velocity, dtype=float)
    c, s = np.cos(phi), np.sin(phi)
    forward = c * vel[..., 0] + s * vel[..., 1]  # along the heading
    sideways = -s * vel[..., 0] + c * vel[..., 1]  # = l_G phi_dot when feasible
    turn = sideways / l_G
    return np.stack([(forward - b / 2 * turn) / r, (forward + b / 2 * turn) / r], axis=-1)


def wheel_rates(phi: ArrayLike, platform_rates: ArrayLike, *, r: float, b: float) -> NDArray[np.float64]:
    """Rolling rates [theta_l_dot, theta_r_dot] [rad/s] from [x_F_dot, y_F_dot, phi_dot].

    Each wheel's rate is the velocity of its contact point along the heading
    divided by r: theta_{l,r}_dot = (v_F . e(phi) -+ (b/2) phi_dot) / r. On a
    feasible motion this inverts Eq. (2) exactly; on an infeasible one the
    sideways part that the wheels cannot produce is left out (it is the
    constraint residual, Eq. (11)). Defined for any l_G.
    """
    phi = np.asarray(phi, dtype=float)
    v = np.asarray(platform_rates, dtype=float)
    forward = np.cos(phi) * v[..., 0] + np.sin(phi) * v[..., 1]
    return np.stack([(forward - b / 2 * v[..., 2]) / r, (forward + b / 2 * v[..., 2]) / r], axis=-1)


def wheel_accelerations(
    phi: ArrayLike, platform_rates: ArrayLike, platform_acc: ArrayLike, *, r: float, b: float
) -> NDArray[np.float64]:
    """Time derivative of :func:`wheel_rates` [rad/s^2], given [x, y, phi] second derivatives."""
    phi = np.asarray(phi, dtype=float)
    v = np.asarray(platform_rates, dtype=float)
    a = np.asarray(platform_acc, dtype=float)
    c, s = np.cos(phi), np.sin(phi)
    forward_dot = c * a[..., 0] + s * a[..., 1] + v[..., 2] * (-s * v[..., 0] + c * v[..., 1])
    return np.stack([(forward_dot - b / 2 * a[..., 2]) / r, (forward_dot + b / 2 * a[..., 2]) / r], axis=-1)


def wheel_angles(t: ArrayLike, rates: ArrayLike) -> NDArray[np.float64]:
    """Wheel angles [rad], 0 at t[0]: the trapezoidal running integral of ``rates`` (N, k) [rad/s] over ``t`` (N,) [s].

    The same sums as ``scipy.integrate.cumulative_trapezoid(rates, t, axis=0, initial=0)``, without importing
    SciPy's integrate package (0.4 s at start-up) for them.
    """
    t = np.asarray(t, dtype=float)
    rates = np.asarray(rates, dtype=float)
    steps = np.diff(t)[:, None] * (rates[1:] + rates[:-1]) / 2.0
    return np.concatenate([np.zeros((1, rates.shape[1])), np.cumsum(steps, axis=0)])


def arm_jacobian(theta: ArrayLike, *, l_1: float, l_2: float) -> NDArray[np.float64]:
    """Eq. (9): the fixed-base 2x2 Jacobian J(theta) of the arm, shape (..., 2, 2) [m/rad]."""
    th = np.asarray(theta, dtype=float)
    t1, t12 = th[..., 0], th[..., 0] + th[..., 1]
    out = np.empty((*th.shape[:-1], 2, 2))
    out[..., 0, 0] = -l_1 * np.sin(t1) - l_2 * np.sin(t12)
    out[..., 0, 1] = -l_2 * np.sin(t12)
    out[..., 1, 0] = l_1 * np.cos(t1) + l_2 * np.cos(t12)
    out[..., 1, 1] = l_2 * np.cos(t12)
    return out


def end_effector_position(q: ArrayLike, *, l_1: float, l_2: float) -> NDArray[np.float64]:
    """(x_E, y_E) [m] from q = [x_F, y_F, phi, theta_1, theta_2]."""
    q = np.asarray(q, dtype=float)
    a1 = q[..., 2] + q[..., 3]
    a2 = a1 + q[..., 4]
    x = q[..., 0] + l_1 * np.cos(a1) + l_2 * np.cos(a2)
    y = q[..., 1] + l_1 * np.sin(a1) + l_2 * np.sin(a2)
    return np.stack([x, y], axis=-1)


def end_effector_velocity(q: ArrayLike, q_dot: ArrayLike, *, l_1: float, l_2: float) -> NDArray[np.float64]:
    """Eq. (8): v_E = v_F + R(phi) J(theta) [theta_1_dot + phi_dot, theta_2_dot] [m/s]."""
    q, qd = np.asarray(q, dtype=float), np.asarray(q_dot, dtype=float)
    jac = arm_jacobian(q[..., 3:5], l_1=l_1, l_2=l_2)
    rel = np.stack([qd[..., 3] + qd[..., 2], qd[..., 4]], axis=-1)
    local = np.einsum("...ij,...j->...i", jac, rel)
    c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
    return qd[..., 0:2] + np.stack([c * local[..., 0] - s * local[..., 1], s * local[..., 0] + c * local[..., 1]], -1)


def system_jacobian(q: ArrayLike, *, r: float, b: float, l_G: float, l_1: float, l_2: float) -> NDArray[np.float64]:
    """Eq. (10): [X_E_dot, Y_E_dot, X_F_dot, Y_F_dot] = J_sys [theta_l_dot, theta_r_dot, theta_1_dot, theta_2_dot].

    Shape (..., 4, 4).
    """
    q = np.asarray(q, dtype=float)
    jac = arm_jacobian(q[..., 3:5], l_1=l_1, l_2=l_2)
    j11, j12, j21, j22 = jac[..., 0, 0], jac[..., 0, 1], jac[..., 1, 0], jac[..., 1, 1]
    zero = np.zeros_like(j11)
    body = np.stack(
        [
            np.stack([r / 2 - j11 * r / b, r / 2 + j11 * r / b, j11, j12], -1),
            np.stack([-(l_G + j21) * r / b, (l_G + j21) * r / b, j21, j22], -1),
            np.stack([zero + r / 2, zero + r / 2, zero, zero], -1),
            np.stack([zero - l_G * r / b, zero + l_G * r / b, zero, zero], -1),
        ],
        -2,
    )
    c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
    rot = np.zeros((*c.shape, 4, 4))
    rot[..., 0, 0] = rot[..., 1, 1] = rot[..., 2, 2] = rot[..., 3, 3] = c
    rot[..., 0, 1] = rot[..., 2, 3] = -s
    rot[..., 1, 0] = rot[..., 3, 2] = s
    return rot @ body
