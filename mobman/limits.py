"""Actuator limits: peak torque and speed of each actuator against the URDF's effort and velocity limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mobman.dynamics import TorqueResult
from mobman.robot import Robot


@dataclass(frozen=True)
class ActuatorCheck:
    """One actuator: peak |torque| [N m or N] and |speed| [rad/s or m/s], each at its time, and the limits.

    A margin is limit - peak: negative when the limit is exceeded.
    """

    name: str
    peak_torque: float
    torque_time: float
    effort_limit: float
    peak_speed: float
    speed_time: float
    velocity_limit: float

    @property
    def torque_margin(self) -> float:
        return self.effort_limit - self.peak_torque

    @property
    def speed_margin(self) -> float:
        return self.velocity_limit - self.peak_speed

    @property
    def exceeded(self) -> bool:
        return self.torque_margin < 0 or self.speed_margin < 0


def check_limits(robot: Robot, result: TorqueResult) -> list[ActuatorCheck]:
    """Every actuator's peaks against its URDF limits (a limit of 0 or less means none: never exceeded)."""
    model = robot.model
    speeds = np.hstack([result.wheel_rate, result.motion.q_dot[:, 3:]])
    out = []
    for k, name in enumerate(robot.actuators):
        idx = model.joints[model.getJointId(name)].idx_v
        effort, velocity = float(model.effortLimit[idx]), float(model.velocityLimit[idx])
        i = int(np.argmax(np.abs(result.tau[:, k])))
        j = int(np.argmax(np.abs(speeds[:, k])))
        out.append(
            ActuatorCheck(
                name,
                float(abs(result.tau[i, k])),
                float(result.motion.t[i]),
                effort if effort > 0 else float("inf"),
                float(abs(speeds[j, k])),
                float(result.motion.t[j]),
                velocity if velocity > 0 else float("inf"),
            )
        )
    return out


def limits_table(checks: list[ActuatorCheck]) -> str:
    """The checks as text; every exceeded limit is marked with '!! EXCEEDS'."""
    lines = [
        f"{'actuator':<24} {'peak |tau|':>11} {'at t [s]':>8} {'limit':>9} {'margin':>9}  "
        f"{'peak |speed|':>12} {'at t [s]':>8} {'limit':>9} {'margin':>9}"
    ]
    for c in checks:
        flag = "  !! EXCEEDS" if c.exceeded else ""
        lines.append(
            f"{c.name:<24} {c.peak_torque:>11.4g} {c.torque_time:>8.2f} {c.effort_limit:>9.4g} "
            f"{c.torque_margin:>9.4g}  "
            f"{c.peak_speed:>12.4g} {c.speed_time:>8.2f} {c.velocity_limit:>9.4g} {c.speed_margin:>9.4g}{flag}"
        )
    return "\n".join(lines)
