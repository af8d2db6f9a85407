"""The ground friction of a skid-steered base, as the model of Kozlowski and Pazderski (2004) needs it.

A skid-steered base turns by sliding its wheels sideways (:mod:`mobman.dynamics.skid_steer`), so its motor
torques depend on two friction coefficients and on where the instantaneous centre of rotation (ICR) lies.
A URDF says none of them: they come from the scenario's ``[skid_steer]`` table (or ``load_robot(...,
skid=SkidFriction(...))``), with the defaults below stated in every summary.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from mobman.errors import RobotError

ROLLING_RESISTANCE = 0.02
"""Default rolling-resistance coefficient f_r [-]: rubber tyres on a hard floor (0.01-0.03)."""
LATERAL_FRICTION = 0.5
"""Default lateral (Coulomb) friction coefficient mu [-] of a sliding tyre on an indoor floor (0.3-0.8)."""
KEYS = ("rolling_resistance", "lateral_friction", "x_icr")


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
        if self.lateral_friction == 0:
            raise RobotError("skid_steer.lateral_friction must be positive: a skid-steered base turns against it")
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
