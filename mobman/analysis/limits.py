"""Actuator limits: peak effort, speed and position range of each actuator against its limits.

The limits are the robot's (:meth:`mobman.robot.Robot.actuator_limits`: the URDF's by one "no limit" rule,
or a scenario's ``[limits]``); wheels turn without position limit. Units follow the joint's kind
(:meth:`mobman.robot.Robot.actuator_units`): N m, rad/s, rad for revolute joints and wheels; N, m/s, m for
prismatic ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mobman.dynamics.inverse import TorqueResult
from mobman.errors import LimitError
from mobman.robot.pinocchio_model import ActuatorLimits
from mobman.robot.units import ANGULAR, Units

INF = float("inf")


@dataclass(frozen=True)
class ActuatorCheck:
    """One actuator's peaks, each at its time, and its limits.

    A margin is limit - peak (for positions: the smaller distance to the
    lower or upper limit): negative when the limit is exceeded.

    Attributes:
        name: the joint's name. kind: "revolute", "prismatic" or "wheel".
        peak_torque [N m or N], torque_time [s], effort_limit.
        peak_speed [rad/s or m/s], speed_time [s], velocity_limit.
        position_min, position_max [rad or m] over the motion, their times [s] and the limits
        (-inf, inf for a wheel).
        unit: the actuator's units. given: which limits ("lower", "upper", "velocity", "effort") a
        scenario's ``[limits]`` gave (the others are the URDF's).
    """

    name: str
    kind: str
    peak_torque: float
    torque_time: float
    effort_limit: float
    peak_speed: float
    speed_time: float
    velocity_limit: float
    position_min: float = 0.0
    position_min_time: float = 0.0
    position_max: float = 0.0
    position_max_time: float = 0.0
    lower_limit: float = -INF
    upper_limit: float = INF
    unit: Units = ANGULAR
    given: tuple[str, ...] = ()

    @property
    def units(self) -> tuple[str, str, str]:
        """Units of (position, speed, effort)."""
        return self.unit.position, self.unit.velocity, self.unit.effort

    @property
    def torque_margin(self) -> float:
        return self.effort_limit - self.peak_torque

    @property
    def speed_margin(self) -> float:
        return self.velocity_limit - self.peak_speed

    @property
    def position_margin(self) -> float:
        return min(self.position_min - self.lower_limit, self.upper_limit - self.position_max)

    @property
    def exceeded(self) -> bool:
        return self.torque_margin < 0 or self.speed_margin < 0 or self.position_margin < 0

    def source(self, limit: str) -> str:
        """Where ``limit`` ("lower", "upper", "velocity", "effort") comes from: "URDF" or "[limits]", by
        :meth:`mobman.robot.ActuatorLimits.source` (the one owner of the rule)."""
        return ActuatorLimits(self.lower_limit, self.upper_limit, self.velocity_limit, self.effort_limit,
                              self.given).source(limit)  # fmt: skip

    def error(self) -> LimitError:
        """The first exceeded limit as an error (effort, then speed, then position)."""
        pos_u, vel_u, eff_u = self.units
        if self.torque_margin < 0:
            return LimitError(self.name, "effort", self.peak_torque, self.effort_limit, self.torque_time, eff_u,
                              self.source("effort"))  # fmt: skip
        if self.speed_margin < 0:
            return LimitError(self.name, "speed", self.peak_speed, self.velocity_limit, self.speed_time, vel_u,
                              self.source("velocity"))  # fmt: skip
        if self.position_max > self.upper_limit:
            return LimitError(self.name, "position", self.position_max, self.upper_limit, self.position_max_time,
                              pos_u, self.source("upper"))  # fmt: skip
        return LimitError(self.name, "position", self.position_min, self.lower_limit, self.position_min_time, pos_u,
                          self.source("lower"))  # fmt: skip

    def reason(self) -> str:
        """The first exceeded limit in a few words (a sweep row's ``error``): effort, then speed, then position."""
        if self.torque_margin < 0:
            peak, limit, at = self.peak_torque, self.effort_limit, self.torque_time
            return f"{self.name} effort {peak:.4g} > limit {limit:.4g} at t={at:.2f} s"
        if self.speed_margin < 0:
            peak, limit, at = self.peak_speed, self.velocity_limit, self.speed_time
            return f"{self.name} speed {peak:.4g} > limit {limit:.4g} at t={at:.2f} s"
        if self.position_max > self.upper_limit:
            return (f"{self.name} position {self.position_max:.4g} > upper limit {self.upper_limit:.4g} at "
                    f"t={self.position_max_time:.2f} s")  # fmt: skip
        return (f"{self.name} position {self.position_min:.4g} < lower limit {self.lower_limit:.4g} at "
                f"t={self.position_min_time:.2f} s")  # fmt: skip


def check_limits(result: TorqueResult) -> list[ActuatorCheck]:
    """Every actuator's peaks along ``result`` against its robot's limits."""
    robot = result.robot
    t = result.motion.t
    positions, speeds = result.actuator_states()
    wheels = {w.joint for w in robot.wheels}
    out = []
    for k, name in enumerate(robot.actuators):
        limits = robot.actuator_limits(name)
        i = int(np.argmax(np.abs(result.tau[:, k])))
        j = int(np.argmax(np.abs(speeds[:, k])))
        lo, hi = int(np.argmin(positions[:, k])), int(np.argmax(positions[:, k]))
        out.append(
            ActuatorCheck(
                name,
                "wheel" if name in wheels else robot.axis_kind(name),
                float(abs(result.tau[i, k])),
                float(t[i]),
                limits.effort,
                float(abs(speeds[j, k])),
                float(t[j]),
                limits.velocity,
                float(positions[lo, k]),
                float(t[lo]),
                float(positions[hi, k]),
                float(t[hi]),
                limits.lower,
                limits.upper,
                robot.actuator_units(name),
                limits.given,
            )
        )
    return out


def _num(value: float) -> str:
    return "-" if not np.isfinite(value) else f"{value:.4g}"


def limits_table(checks: list[ActuatorCheck]) -> str:
    """The checks as text with units; every exceeded limit is marked with '!! EXCEEDS'."""
    head = (
        f"{'actuator':<24} {'type':<9} {'peak |effort|':>13} {'at t [s]':>8} {'limit':>9} {'margin':>9}  "
        f"{'peak |speed|':>12} {'at t [s]':>8} {'limit':>9} {'margin':>9}  "
        f"{'position range':>21} {'limits':>19} {'margin':>9}"
    )
    width = max([24, *(len(c.name) for c in checks)])  # wide joint names widen the column, not shift the rest
    head = f"{'actuator':<{width}}" + head[24:]
    lines = [head]
    for c in checks:
        pos_u, vel_u, eff_u = c.units
        flag = "  !! EXCEEDS" if c.exceeded else ""
        if c.kind == "wheel":
            pos_range, pos_limits, pos_margin = "(turns freely)", "-", "-"
        else:
            pos_range = f"{c.position_min:.4g}..{c.position_max:.4g} {pos_u}"
            bounded = np.isfinite(c.lower_limit) or np.isfinite(c.upper_limit)
            pos_limits = f"{_num(c.lower_limit)}..{_num(c.upper_limit)}" if bounded else "-"
            pos_margin = _num(c.position_margin)
        lines.append(
            f"{c.name:<{width}} {c.kind:<9} {c.peak_torque:>8.4g} {eff_u:<4} {c.torque_time:>8.2f} "
            f"{_num(c.effort_limit):>9} {_num(c.torque_margin):>9}  "
            f"{c.peak_speed:>6.4g} {vel_u:<5} {c.speed_time:>8.2f} {_num(c.velocity_limit):>9} "
            f"{_num(c.speed_margin):>9}  {pos_range:>21} {pos_limits:>19} {pos_margin:>9}{flag}"
        )
    return "\n".join(lines)
