"""The ground's reaction on the whole robot, its zero-moment point and the force-angle measure.

The ground is the only body that touches the robot besides gravity, so
(Newton-Euler for the whole system, about its centre of mass c):

    F_ground = dh_lin/dt - m g,        N_ground,c = dh_ang/dt,

with h the centroidal momentum and g = (0, 0, -g) Pinocchio's gravity.
Pinocchio's ``computeCentroidalMomentumTimeVariation`` gives dh/dt from the
exact (q, v, a) of the motion on the full model (wheels spinning, so their
gyroscopic and spin-up terms count). The planar root joint is not a
support: it only prescribes the base's motion, whose vertical, roll and
pitch accelerations are zero, so dh/dt is the free-floating robot's.

The zero-moment point p = (p_x, p_y, z_g) on the ground plane is where the
ground wrench has no horizontal moment; with r = c - p, h = c_z - z_g:

    p_x = c_x - (h F_x + N_y) / F_z,    p_y = c_y - (h F_y - N_x) / F_z.

A robot accelerating by a without rotating has N = 0, F_x = m a and
F_z = m g: its ZMP lies h a / g behind the centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.dynamics.inverse import TorqueResult
from mobman.robot.robot import Robot


@dataclass(frozen=True)
class GroundWrench:
    """The ground's total force and moment on the robot, per sample (world frame).

    Attributes:
        force: (N, 3) ground reaction force [N].
        moment: (N, 3) its moment about the centre of mass [N m].
        com: (N, 3) centre of mass [m].
        mass: total mass [kg].
    """

    force: NDArray[np.float64]
    moment: NDArray[np.float64]
    com: NDArray[np.float64]
    mass: float


def ground_wrench(robot: Robot, result: TorqueResult) -> GroundWrench:
    """Ground reaction from the rate of change of the centroidal momentum over ``result``'s motion."""
    m = result.motion
    q, v, a = robot.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
    model = robot.model
    data = model.createData()
    n = len(m.t)
    dh = np.empty((n, 6))
    com = np.empty((n, 3))
    for i in range(n):  # Pinocchio has no batched centroidal call
        dh[i] = pin.computeCentroidalMomentumTimeVariation(model, data, q[i], v[i], a[i]).vector
        com[i] = data.com[0]
    mass = float(data.mass[0])
    return GroundWrench(dh[:, :3] - mass * np.asarray(model.gravity.linear), dh[:, 3:].copy(), com, mass)


def zero_moment_point(wrench: GroundWrench, ground_z: float) -> NDArray[np.float64]:
    """(N, 2) world (x, y) of the ZMP on the ground plane z = ``ground_z`` [m]; NaN where F_z <= 0 (lift-off)."""
    f, n, c = wrench.force, wrench.moment, wrench.com
    h = c[:, 2] - ground_z
    fz = np.where(f[:, 2] > 0.0, f[:, 2], np.nan)
    return np.stack([c[:, 0] - (h * f[:, 0] + n[:, 1]) / fz, c[:, 1] - (h * f[:, 1] - n[:, 0]) / fz], -1)


def force_angle_measure(
    wrench: GroundWrench, polygon_world: NDArray[np.float64], ground_z: float
) -> NDArray[np.float64]:
    """Force-angle stability measure of Papadopoulos and Rey (1996) [N rad], per sample.

    Each edge of the support polygon (N, P, 2, counter-clockwise, world) is
    a tip-over axis a_i. The net force and moment the ground must balance,
    f_r = -F_ground and n_r about c, are reduced to the plane normal to a_i:
    f_i = (I - a a^T) f_r, n_i = (a a^T) n_r, and the moment replaced by the
    couple f_i* = f_i + (l^ x n_i) / |l|, with l the normal from c to the
    axis. theta_i is the angle between f_i* and l, positive when f_i* points
    inside the axis. beta = min_i theta_i |f_i*|; negative means tip-over
    about the axis that gives the minimum.
    """
    c = wrench.com[:, None, :]  # (N, 1, 3)
    f_r = -wrench.force[:, None, :]
    n_r = -wrench.moment[:, None, :]
    n_pts = polygon_world.shape[1]
    z = np.full(polygon_world.shape[:2] + (1,), ground_z)
    p0 = np.concatenate([polygon_world, z], -1)  # (N, P, 3)
    p1 = np.roll(p0, -1, axis=1)
    axis = p1 - p0
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    rel = p1 - c
    ell = rel - np.sum(rel * axis, -1, keepdims=True) * axis
    ell_len = np.linalg.norm(ell, axis=-1, keepdims=True)
    ell_hat = ell / ell_len
    f_i = f_r - np.sum(f_r * axis, -1, keepdims=True) * axis
    n_i = np.sum(n_r * axis, -1, keepdims=True) * axis
    f_star = f_i + np.cross(ell_hat, n_i) / ell_len
    # Signed angle from f* to l about the axis: positive when f* passes inside the edge.
    sin = np.sum(np.cross(ell_hat, f_star) * axis, -1)
    cos = np.sum(f_star * ell_hat, -1)
    theta = np.arctan2(sin, cos)
    beta = theta * np.linalg.norm(f_star, axis=-1)
    return np.min(beta, axis=1) if n_pts else np.full(len(c), np.nan)
