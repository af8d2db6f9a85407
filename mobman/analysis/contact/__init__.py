"""Ground contact of a motion: ground reaction, ZMP, tip-over margin, wheel loads and friction usage.

- :mod:`mobman.analysis.contact.geometry`: contact points from the URDF, the support polygon, signed distances.
- :mod:`mobman.analysis.contact.wrench`: the ground wrench from the centroidal momentum, the ZMP, the
  force-angle measure.
- :mod:`mobman.analysis.contact.loads`: the load distribution rule and the drive wheels' traction.
- :mod:`mobman.analysis.contact.wheels`: every base's wheels: contacts moving with their steering, per-wheel
  ground forces from the multipliers of each wheel's rows (Swedish wheels along their rollers' axes) or the
  skid-steer friction model.
- :mod:`mobman.analysis.contact.analysis`: :func:`analyse_contact`, its :class:`ContactResult`, columns and summary.
"""

from mobman.analysis.contact.analysis import (
    DEFAULT_MU,
    ContactResult,
    analyse_contact,
    contact_columns,
    contact_summary,
    parse_ground,
)
from mobman.analysis.contact.geometry import (
    ContactError,
    ContactGeometry,
    contact_geometry,
    convex_hull,
    signed_distance,
)
from mobman.analysis.contact.loads import LoadDistribution, minimum_norm_loads, unilateral_loads, wheel_traction
from mobman.analysis.contact.wrench import GroundWrench, force_angle_measure, ground_wrench, zero_moment_point

__all__ = [
    "DEFAULT_MU",
    "ContactError",
    "ContactGeometry",
    "ContactResult",
    "GroundWrench",
    "LoadDistribution",
    "analyse_contact",
    "contact_columns",
    "contact_geometry",
    "contact_summary",
    "convex_hull",
    "force_angle_measure",
    "ground_wrench",
    "minimum_norm_loads",
    "parse_ground",
    "signed_distance",
    "unilateral_loads",
    "wheel_traction",
    "zero_moment_point",
]
