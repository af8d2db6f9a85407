"""The paper's robot: kinematic and dynamic parameters (Tables 1 and 2).

Symbols follow the paper. G is the platform's centre of mass, on the wheel
axle midway between the wheels; F is the arm's mount point, l_G ahead of G
along the heading. Table 1 gives the platform length as 2 l_G = 1 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from mobman.errors import RobotError

NON_NEGATIVE = ("l_11", "l_22", "wheel_mass")
"""Fields that may be 0; every other field must be positive."""


@dataclass(frozen=True)
class PaperParameters:
    """Tables 1 and 2 of the paper, SI units.

    Attributes:
        b: wheel track, distance between the wheels [m].
        l_G: distance from G to F along the heading [m].
        r: wheel radius [m].
        l_1: length of link 1 [m].
        l_11: distance from joint 1 to the centre of mass of link 1 [m].
        l_2: length of link 2 [m].
        l_22: distance from joint 2 to the centre of mass of link 2 [m].
        m_0: platform mass [kg].
        m_1: mass of link 1 [kg].
        m_2: mass of link 2 [kg].
        J_0: platform moment of inertia about the vertical through G [kg m^2].
        J_1: link 1 moment of inertia about the vertical through its centre
            of mass [kg m^2].
        J_2: link 2 moment of inertia about the vertical through its centre
            of mass [kg m^2].
        wheel_mass: mass of each driven wheel [kg]; the paper takes the wheels
            as massless (0).
    """

    b: float = 0.6
    l_G: float = 0.5
    r: float = 0.2
    l_1: float = 0.5
    l_11: float = 0.25
    l_2: float = 0.5
    l_22: float = 0.25
    m_0: float = 50.0
    m_1: float = 4.0
    m_2: float = 3.5
    J_0: float = 1.417
    J_1: float = 0.030
    J_2: float = 0.036
    wheel_mass: float = 0.0

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            if not ok or value < 0 or (value == 0 and field.name not in NON_NEGATIVE):
                need = "finite and at least 0" if field.name in NON_NEGATIVE else "finite and positive"
                raise RobotError(f"PaperParameters.{field.name} must be {need}, got {value!r}")
        for part, whole in (("l_11", "l_1"), ("l_22", "l_2")):
            if getattr(self, part) > getattr(self, whole):
                raise RobotError(
                    f"PaperParameters.{part}={getattr(self, part)!r} m lies beyond the link's length "
                    f"{whole}={getattr(self, whole)!r} m"
                )


PAPER = PaperParameters()
