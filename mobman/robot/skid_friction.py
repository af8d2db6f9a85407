"""The ground friction of a skid-steered base, as the model of Kozlowski and Pazderski (2004) needs it.

A skid-steered base turns by sliding its wheels sideways (:mod:`mobman.dynamics.skid_steer`), so its motor
torques depend on two friction coefficients and on where the instantaneous centre of rotation (ICR) lies.
A URDF says none of them: they come from the scenario's ``[skid_steer]`` table (or ``load_robot(...,
skid=SkidFriction(...))``), with the defaults below stated in every summary.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from mobman.errors import RobotError

if TYPE_CHECKING:
    from mobman.robot.pinocchio_model import Robot

ROLLING_RESISTANCE = 0.02
"""Default rolling-resistance coefficient f_r [-]: rubber tyres on a hard floor (0.01-0.03)."""
LATERAL_FRICTION = 0.5
"""Default lateral (Coulomb) friction coefficient mu [-] of a sliding tyre on an indoor floor (0.3-0.8)."""
KEYS = ("rolling_resistance", "lateral_friction", "x_icr")


RANGES = {
    "rolling_resistance": (0.0, 0.3, "a tyre's rolling resistance: 0.01-0.03 on a hard floor, 0.3 in loose sand"),
    "lateral_friction": (0.05, 2.0, "a tyre's sliding friction: 0.1 on ice, 0.3-0.8 indoors, 1-2 on dry asphalt"),
}
"""[-] The coefficients a tyre on a floor can have (closed ranges; the lateral friction's from 0.05, since a
skid-steered base turns against it): beyond, a typo or another unit, not a floor. 1e300 overflowed the dynamics
with a message blaming the motion."""


@dataclass(frozen=True)
class SkidFriction:
    """Friction and ICR of a skid-steered base.

    Attributes:
        rolling_resistance: f_r [-]: each wheel's longitudinal resistance f_r N_i against its motion.
        lateral_friction: mu [-]: each wheel's sideways Coulomb friction mu N_i against its sliding.
        x_icr: where the ICR lies along the root link's x, from its origin [m]; None: the middle of the
            wheelbase (the mean x of the wheel contacts). Kozlowski and Pazderski measure x_ICR from the
            centre of mass; the summary gives both.
        given: the keys given (the others are defaults).
    """

    rolling_resistance: float = ROLLING_RESISTANCE
    lateral_friction: float = LATERAL_FRICTION
    x_icr: float | None = None
    given: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for key, value in (("rolling_resistance", self.rolling_resistance),
                           ("lateral_friction", self.lateral_friction)):  # fmt: skip
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise RobotError(f"skid_steer.{key} must be a finite number >= 0 [-], got {value!r}")
            low, high, what = RANGES[key]
            if not low <= value <= high:
                raise RobotError(f"skid_steer.{key} = {value!r} [-] is outside {low:g}..{high:g}, {what}")
        if self.rolling_resistance >= self.lateral_friction:
            raise RobotError(
                f"skid_steer.rolling_resistance = {self.rolling_resistance!r} [-] is not below lateral_friction = "
                f"{self.lateral_friction!r}: a wheel that resists rolling more than the floor holds it slides instead "
                "(the model's wheels roll without longitudinal slip)"
            )
        x = self.x_icr
        if x is not None and (isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x)):
            raise RobotError(f"skid_steer.x_icr must be a finite number [m], got {x!r}")


def skid_friction_from_table(table: Mapping[str, object], where: str = "skid_steer") -> SkidFriction:
    """A :class:`SkidFriction` from a scenario table (keys :data:`KEYS`); an unknown key is refused by name."""
    unknown = [k for k in table if k not in KEYS]
    if unknown:
        raise RobotError(f"unknown key {where}.{unknown[0]!r} (known: {', '.join(KEYS)})")
    values = {k: table[k] for k in KEYS if k in table}
    return SkidFriction(**values, given=tuple(values))  # type: ignore[arg-type]


def with_skid(robot: Robot, given: Mapping[str, object] | Sequence[tuple[str, object]] | None) -> Robot:
    """``robot`` with its skid-steer friction (``given``: the ``[skid_steer]`` table, or None for the defaults).

    For a skid-steered base F stays the root link's origin, and ``reference_offset`` becomes -x_ICR: F lies that
    far ahead of the ICR point, as a differential drive's F lies ahead of its axle midpoint, so the platform
    motions of a differential drive keep v_y + x_ICR omega = 0. Other bases are returned as they are; ``given``
    for one of them is an error.
    """
    if robot.base is None or robot.base.kind != "skid_steer":
        if given is not None:
            kind = "differential" if robot.base is None else robot.base.kind
            raise RobotError(f"{robot.name}: skid_steer friction applies to a skid_steer base, not to a {kind} one")
        return robot
    friction = SkidFriction() if given is None else skid_friction_from_table(dict(given))
    xs = [w.centre[0] for w in robot.base.wheels]
    x_icr = float(sum(xs) / len(xs)) if friction.x_icr is None else float(friction.x_icr)
    if not min(xs) < x_icr < max(xs):
        raise RobotError(f"skid_steer.x_icr = {x_icr:g} m must lie within the wheelbase [{min(xs):g}, {max(xs):g}] m "
                         "(along the root link's x)")  # fmt: skip
    return replace(robot, skid=friction, reference_offset=-x_icr)
