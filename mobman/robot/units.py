"""Units by joint kind: the one table every output (result files, summaries, figures, errors) reads.

A revolute or continuous joint moves in rad, rad/s, rad/s^2, rad/s^3 and is driven by a torque in N m; a
prismatic joint moves in m, m/s, m/s^2, m/s^3 and is driven by a force in N. :class:`mobman.robot.Robot`
answers an actuator's kind (``axis_kind``) and units (``actuator_units``) from this table. It imports
neither NumPy nor Pinocchio, so that writing a file of samples stays light.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Units:
    """SI units of a coordinate and of what acts along it, as text ("rad", "N m"...)."""

    position: str
    velocity: str
    acceleration: str
    jerk: str
    effort: str


ANGULAR = Units("rad", "rad/s", "rad/s^2", "rad/s^3", "N m")
LINEAR = Units("m", "m/s", "m/s^2", "m/s^3", "N")
ROOT_UNITS = {"x_F": LINEAR, "y_F": LINEAR, "phi": ANGULAR}
"""Units of the root joint's three coordinates (x_F, y_F, phi); effort is the generalised force."""
AXIS_KINDS = ("revolute", "prismatic", "continuous")
"""How an actuator moves: about an axis within limits, along an axis, or about an axis without limits."""
UNITS_BY_KIND = {"revolute": ANGULAR, "continuous": ANGULAR, "prismatic": LINEAR}


def units_of(kind: str) -> Units:
    """The units of a joint of axis kind ``kind`` (:data:`AXIS_KINDS`)."""
    return UNITS_BY_KIND[kind]
