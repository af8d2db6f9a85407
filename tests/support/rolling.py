"""The independent no-slip check: each wheel's contact-point velocity from Pinocchio's joint velocities."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def largest_contact_speed(robot, motion, result) -> float:  # type: ignore[no-untyped-def]
    """The largest horizontal speed [m/s] of a wheel's ground contact point along ``motion``.

    The full model's states from ``result``'s wheel angles, rates and accelerations; each wheel's
    contact point lies one radius below its centre: v_c = v + w x (0, 0, -r). Zero when the wheels roll.
    """
    q, v, _ = robot.full_state(
        motion.q, motion.q_dot, motion.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc
    )
    data = robot.model.createData()
    worst = 0.0
    for qi, vi in zip(q, v):
        pin.forwardKinematics(robot.model, data, qi, vi)
        for wheel in robot.wheels:
            vel = pin.getVelocity(robot.model, data, robot.model.getJointId(wheel.joint), pin.LOCAL_WORLD_ALIGNED)
            contact = vel.linear + np.cross(vel.angular, [0.0, 0.0, -wheel.radius])
            worst = max(worst, float(np.max(np.abs(contact[:2]))))
    return worst
