"""Normal loads at the contacts and the drive wheels' traction.

Rigid flat ground and point contacts: the normal forces N_k at the contact
points p_k (ground plane, root frame) balance the ground's vertical force
and its two tipping moments, i.e. their centre of pressure is the ZMP z:

    sum_k N_k = F_z,    sum_k N_k (p_k - z) = 0.

Three equations: with three contacts they fix the loads (statics); with
more the problem is statically indeterminate and a *load distribution rule*
picks one. The default, :func:`minimum_norm_loads`, is the minimum-norm
solution, which is also the linear compliant suspension with equal
stiffness at every contact under a rigid chassis (spring deflections are a
plane, so the loads lie in the span of [1, x_k, y_k], which is exactly the
minimum-norm solution). A negative load means that contact would have to
pull: it lifts off, and the rule no longer holds there.
:func:`unilateral_loads` is the same suspension with springs that cannot
pull (contacts lift off). Any callable with the signature of
:data:`LoadDistribution` can replace either.

Traction: casters roll and swivel freely (no tangential force), so the
drive wheels carry the whole horizontal ground force. Along its heading a
drive wheel transmits F_long = (tau - tau_d - tau_w) / r, its spin balance: motor
torque tau, tau_d = d theta_dot + f tanh(theta_dot / V_EPS) what the joint's
URDF damping d and friction f take (they act inside the joint, between wheel
and chassis, and push nothing on the ground), and tau_w the torque the wheel
body's own motion takes (RNEA of the wheel, I_w theta_ddot for a balanced
wheel of axle inertia I_w). Sideways the two
wheels share the no-slip force: the constraint force -A^T lambda of
Eq. (14) is lambda n(phi), n = (-sin phi, cos phi) the platform's left, so
lambda > 0 means the ground pushes the platform to its left. Only the sum is
determined (both rows act on one axle line), and the share is taken in
proportion to the wheels' normal loads.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.dynamics.inverse import TorqueResult, wheels_have_inertia
from mobman.robot.pinocchio_model import dissipative_efforts
from mobman.robot.robot import Robot

LoadDistribution = Callable[[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]
"""(points (K, 2) [m], vertical force (N,) [N], centre of pressure (N, 2) [m]) -> normal loads (N, K) [N]."""


def minimum_norm_loads(
    points: NDArray[np.float64], vertical: NDArray[np.float64], cop: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The minimum-norm loads (equal-stiffness suspension) with sum N = F_z and centre of pressure ``cop``."""
    a = np.vstack([np.ones(len(points)), points.T])  # (3, K)
    b = np.stack([vertical, vertical * cop[:, 0], vertical * cop[:, 1]], 0)  # (3, N)
    return (np.linalg.pinv(a) @ b).T


LIFT_OFF_ITERATIONS = 50
"""Most active-set updates :func:`unilateral_loads` tries per sample."""


def unilateral_loads(
    points: NDArray[np.float64], vertical: NDArray[np.float64], cop: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Equal-stiffness springs that only push: N_k = max(d_k, 0), d = a + b x + c y the chassis' plane.

    Where :func:`minimum_norm_loads` is non-negative it is the answer; at
    the other samples an active-set iteration (solve on the touching
    contacts, keep those whose deflection is positive, repeat) finds the
    plane. When the centre of pressure is outside the support polygon no
    such plane exists (the robot tips) and the minimum-norm loads are kept.
    """
    loads = minimum_norm_loads(points, vertical, cop)
    basis = np.column_stack([np.ones(len(points)), points])  # (K, 3): deflection = basis @ plane
    for i in np.flatnonzero(np.any(loads < 0.0, axis=1)):
        target = vertical[i] * np.array([1.0, cop[i, 0], cop[i, 1]])
        active = loads[i] > 0.0
        for _ in range(LIFT_OFF_ITERATIONS):
            a = basis[active]
            plane = np.linalg.pinv(a.T @ a) @ target  # a.T @ (a @ plane) = target
            deflection = basis @ plane
            touching = deflection > 0.0
            if np.array_equal(touching, active):
                if np.allclose(basis[active].T @ deflection[active], target, rtol=1e-9, atol=1e-9):
                    loads[i] = np.where(active, deflection, 0.0)
                break
            active = touching
    return loads


def wheel_spin_torques(robot: Robot, result: TorqueResult) -> NDArray[np.float64]:
    """(N, 2) torque [N m] each drive wheel's joint needs for the wheel body's own motion, contact aside.

    The wheel is a leaf body, so RNEA's torque at its joint is the axle
    component of its rate of momentum minus gravity (I_w theta_ddot for a
    balanced, symmetric wheel; exact for any wheel body). Zero for massless wheels.
    """
    m = result.motion
    if not wheels_have_inertia(robot):
        return np.zeros((len(m.t), 2))
    q, v, a = robot.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
    model = robot.model
    data = model.createData()
    idx = [model.joints[model.getJointId(w.joint)].idx_v for w in robot.wheels]
    return np.array([pin.rnea(model, data, q[i], v[i], a[i])[idx] for i in range(len(q))]).reshape(-1, 2)


def wheel_traction(
    robot: Robot, result: TorqueResult, wheel_normal: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Longitudinal (ahead) and lateral (left) ground force on each drive wheel, (N, 2) each [N].

    ``wheel_normal`` (N, 2): the drive wheels' normal loads, which set their
    share of the sideways force (equal shares where both are zero).
    """
    radius = robot.wheels[0].radius
    damping, friction = robot.dissipation()
    inside = dissipative_efforts(damping[:2], friction[:2], result.wheel_rate)  # the joints' own, not the ground's
    longitudinal = (result.tau[:, :2] - inside - wheel_spin_torques(robot, result)) / radius
    total = wheel_normal.sum(axis=1, keepdims=True)
    share = np.divide(wheel_normal, total, out=np.full_like(wheel_normal, 0.5), where=np.abs(total) > 0)
    lateral = result.lam[:, None] * share
    return longitudinal, lateral
