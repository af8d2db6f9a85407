"""The limits a retiming keeps: the robot's effort and velocity limits (times a margin) and a lateral-force bound.

The robot's limits are :meth:`mobman.robot.Robot.actuator_limits`: the URDF's, or a scenario's ``[limits]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mobman.retime.path import PathCoefficients
from mobman.retime.reachability import RetimeError
from mobman.robot.robot import Robot

MAX_MARGIN = 1.0
"""The largest margin: the URDF's effort and velocity limits are the actuators' ratings, and a margin is the
fraction of them a retiming may use (beyond 1 it plans a motion the motors cannot give; --margin 1e9 made a
retimed motion of 0.1 ms, two samples)."""
LATERAL = "lambda"
"""Name of the lateral constraint force of Eq. (14) among the constrained quantities."""


@dataclass(frozen=True)
class RetimeLimits:
    """Bounds of the retiming, in ``robot.actuators`` order (inf: no limit).

    Attributes:
        names: the actuators.
        effort: (m,) |tau| bound [N m or N] (the actuator's effort limit x margin).
        velocity: (m,) |speed| bound [rad/s or m/s] (velocity limit x margin; wheel rates for the wheels).
        lateral_force: |lambda| bound [N] (inf: none).
        margin: the factor applied to the URDF limits.
    """

    names: tuple[str, ...]
    effort: NDArray[np.float64]
    velocity: NDArray[np.float64]
    lateral_force: float
    margin: float

    @property
    def bounds(self) -> NDArray[np.float64]:
        """(m + 1,) bound of each constrained quantity: the efforts, then lambda."""
        return np.append(self.effort, self.lateral_force)

    @property
    def quantity_names(self) -> tuple[str, ...]:
        return (*self.names, LATERAL)


def urdf_limits(robot: Robot, margin: float = 1.0, lateral_force: float | None = None) -> RetimeLimits:
    """Effort and velocity limits of every actuator (the robot's: the URDF's or ``[limits]``), times ``margin``.

    ``margin``: in (0, :data:`MAX_MARGIN`], the fraction of the limits the retiming may use.
    """
    number = isinstance(margin, (int, float)) and not isinstance(margin, bool)
    if not (number and math.isfinite(margin) and 0 < margin <= MAX_MARGIN):
        raise RetimeError(
            f"margin must be a positive number at most {MAX_MARGIN:g} (0 < margin <= {MAX_MARGIN:g}: the fraction of "
            f"the URDF effort and velocity limits the retimed motion may use), got {margin!r}"
        )
    if lateral_force is not None and not (math.isfinite(lateral_force) and lateral_force > 0):
        raise RetimeError(f"the lateral force bound must be positive and finite [N], got {lateral_force!r}")
    effort, velocity = [], []
    for name in robot.actuators:
        limits = robot.actuator_limits(name)
        effort.append(limits.effort * margin)  # inf (no limit) stays inf
        velocity.append(limits.velocity * margin)
    lateral = np.inf if lateral_force is None else float(lateral_force)
    return RetimeLimits(robot.actuators, np.array(effort), np.array(velocity), lateral, float(margin))


def unlimited_actuators(limits: RetimeLimits) -> tuple[str, ...]:
    """The actuators with neither an effort nor a velocity limit: nothing but the others bounds their speed."""
    free = ~np.isfinite(limits.effort) & ~np.isfinite(limits.velocity)
    return tuple(name for name, f in zip(limits.names, free) if f)


def check_limited(limits: RetimeLimits, robot: Robot) -> None:
    """A RetimeError naming the actuators without any limit (a retiming would run them as fast as the others allow)."""
    free = unlimited_actuators(limits)
    if free:
        lock = "name passive the joints no motor drives (passive = [...]), " if robot.lockable(free) else ""
        raise RetimeError(
            f"{', '.join(free)} {'has' if len(free) == 1 else 'have'} no effort or velocity limit: the retiming would "
            f"drive {'it' if len(free) == 1 else 'them'} as fast as the other limits allow; give limits in the "
            f"URDF or the scenario's [limits], {lock}or pass --allow-unlimited"
        )


def check_standstill(robot: Robot, co: PathCoefficients, limits: RetimeLimits) -> None:
    """A limit broken at rest (gravity beyond an effort limit) makes the path infeasible: a RetimeError naming it."""
    bounds = limits.bounds
    over = np.abs(co.c) > bounds * (1 + 1e-12)
    if over.any():
        i, k = np.argwhere(over)[0]
        name = limits.quantity_names[k]
        unit = "N" if name == LATERAL else robot.actuator_units(name).effort
        raise RetimeError(
            f"{name} needs {abs(co.c[i, k]):.4g} {unit} at rest at s={co.s[i]:.4g} s of the path "
            f"(q={np.round(co.path.q[i], 4).tolist()}), beyond its limit {bounds[k]:.4g} "
            f"(margin {limits.margin:g}): no speed makes this path feasible"
        )
