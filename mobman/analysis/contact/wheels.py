"""Where every wheel of a base touches the ground along a motion, and the tangential force it must transmit there.

On a differential drive the wheels and the support points stay where :func:`contact_geometry` puts them and the
drive wheels' forces are :func:`mobman.analysis.contact.loads.wheel_traction`'s. On every other base:

- **Contacts.** Each wheel touches the ground straight below its centre (it stays upright). A steered wheel's
  or an off-centred caster's centre moves with its steering joint: the caster's contact lies the trail d
  behind its swivel axis, along the wheel's rolling direction, and turns with the swivel angle beta(t) of the
  motion (:func:`mobman.dynamics.bases.swivel_angles`, carried by ``result.wheel_angle``). The centres come
  from the full model's forward kinematics at each sample, expressed in the root joint's frame, so the support
  polygon (the convex hull of the wheels' and the support points' contacts) is the one of that sample.
- **Ideal rolling** (mecanum, steered, caster). Eq. (14), M a + V = E tau - A^T lambda, with the rows of
  :class:`constraints.RollingWheelConstraint` (Campion, Bastin and d'Andrea-Novel, 1996): a standard wheel
  (fixed, steered, caster) has two rows, world x and y of its contact point's velocity, so -(lambda_2i,
  lambda_2i+1) is the whole tangential force of the ground on that wheel (its rolling-direction and lateral
  parts alike). A Swedish wheel has one row, u^T v_C, u = cos(gamma) a + sin(gamma) (z x a) the roller's axis
  (a the wheel's spin axis): the free roller lets the contact slide across u without resistance, so the ground
  can only push along u, F = -lambda u, and |F| = |lambda|. Its rolling-direction part is lambda sin(gamma).
- The rolling-direction part of every wheel equals its spin balance (tau - tau_w) / r (tau the joint's effort,
  tau_w what the wheel's own body takes): the wheel turns about its axle only through that force's moment r F.
  The multipliers give it directly; the motors' torques would too, but they include the joints' URDF damping
  and friction, which act inside the joint and leave the ground forces unchanged.
- **Skid-steer** (:mod:`mobman.dynamics.skid_base`): the rolling rows' multipliers are the traction, the
  friction model adds its rolling resistance -f_r N_i sgn(v_x,i) along the heading and its lateral Coulomb
  force -mu_lat N_i sgn(v_y,i) (Kozlowski and Pazderski, 2004), with the model's own normal loads: while it
  turns each wheel's lateral force sits at mu_lat N_i, so its friction usage is at least mu_lat / mu.

Directions, per wheel: ``longitudinal`` along a x z, where a positive spin rate rolls the wheel (ahead for
wheels whose axle points left); ``lateral`` along the spin axis a. Skid-steer: ahead and left of the heading.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.dynamics.inverse import TorqueResult
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]


@dataclass(frozen=True)
class WheelFrames:
    """Each base wheel's contact and axle along a motion (N samples, W wheels), in the root joint's frame.

    Attributes:
        contact: (N, W, 2) contact points (x ahead, y left) [m].
        axis: (N, W, 2) unit spin axes in the ground plane [-].
        world_axis: (N, W, 2) the same in the world [-].
    """

    contact: Arr
    axis: Arr
    world_axis: Arr


def wheel_frames(robot: Robot, result: TorqueResult) -> WheelFrames:
    """The base wheels' contacts below their centres and their spin axes at every sample (forward kinematics)."""
    m = result.motion
    q, _, _ = robot.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
    return wheel_frames_at(robot, q)


def wheel_frames_at(robot: Robot, q: Arr) -> WheelFrames:
    """:func:`wheel_frames` at full-model configurations ``q`` (N, nq)."""
    model = robot.model
    data = model.createData()
    ids = [model.getJointId(w.joint) for w in robot.wheels]
    root = model.getJointId("root_joint")
    n, k = len(q), len(ids)
    contact, axis, world = np.empty((n, k, 2)), np.empty((n, k, 2)), np.empty((n, k, 2))
    for i in range(n):
        pin.computeJointJacobians(model, data, q[i])
        base = data.oMi[root]
        rot = base.rotation[:2, :2]
        for j, jid in enumerate(ids):
            a = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)[3:, model.joints[jid].idx_v]
            a2 = a[:2] / np.hypot(a[0], a[1])
            world[i, j] = a2
            axis[i, j] = rot.T @ a2
            contact[i, j] = rot.T @ (data.oMi[jid].translation[:2] - base.translation[:2])
    return WheelFrames(contact, axis, world)


def world_wheel_forces(robot: Robot, lam: Arr, world_axis: Arr) -> Arr:
    """(N, W, 2) the world (x, y) ground force on each wheel of an ideal base from the multipliers ``lam`` (N, k)
    of its rows [N] (module docstring: a standard wheel's two rows, a Swedish wheel's one along its roller axis)."""
    n, w = world_axis.shape[:2]
    force = np.empty((n, w, 2))
    row = 0
    for j, wheel in enumerate(robot.wheels):
        a = world_axis[:, j]
        if wheel.roller_angle is None:
            force[:, j] = -lam[:, row : row + 2]
            row += 2
        else:
            g = wheel.roller_angle
            u = np.cos(g) * a + np.sin(g) * np.stack([-a[:, 1], a[:, 0]], -1)  # cos g a + sin g (z x a)
            force[:, j] = -lam[:, row : row + 1] * u
            row += 1
    return force


def ideal_wheel_forces(robot: Robot, result: TorqueResult, world_axis: Arr) -> tuple[Arr, Arr]:
    """(N, W) rolling-direction and lateral ground forces on each wheel of an ideal base from the multipliers [N].

    ``world_axis`` (N, W, 2): each wheel's spin axis in the world (:func:`wheel_frames`).
    """
    lam = result.multipliers
    if lam is None:
        raise ValueError("the torque result carries no multipliers of the wheels' rows")
    force = world_wheel_forces(robot, lam, world_axis)
    rolling = np.stack([world_axis[..., 1], -world_axis[..., 0]], -1)  # a x z
    return np.sum(force * rolling, -1), np.sum(force * world_axis, -1)


def skid_wheel_forces(result: TorqueResult) -> tuple[Arr, Arr]:
    """(N, W) ground forces on each skid-steered wheel ahead and to the left of the heading [N]: the traction
    plus the rolling resistance, and the lateral Coulomb friction of the model (module docstring)."""
    from mobman.dynamics.skid_steer import V_SMOOTH

    sol = result.skid  # type: ignore[attr-defined]
    friction = result.friction  # type: ignore[attr-defined]
    resistance = -friction.rolling_resistance * sol.loads * np.tanh(sol.rolling / V_SMOOTH)
    lateral = -friction.lateral_friction * sol.loads * np.tanh(sol.sliding / V_SMOOTH)
    return sol.longitudinal + resistance, lateral
