"""Trajectory planners: soft motion, polynomials, platform motions."""

from mobman.trajectories.platform import (
    AxisPlatform,
    AxisPolynomial,
    HeadingAlongPath,
    HeadingFromConstraint,
    PlatformMotion,
    PolynomialPlatform,
    PoseWaypoints,
    Unicycle,
    WaypointPath,
    feasible_paper_platform,
    published_platform,
)
from mobman.trajectories.polynomial import PolynomialTrajectory, poly3, poly5, poly7
from mobman.trajectories.seven_segment import SoftMotion, soft_motion

__all__ = [
    "AxisPlatform",
    "AxisPolynomial",
    "PoseWaypoints",
    "HeadingAlongPath",
    "WaypointPath",
    "HeadingFromConstraint",
    "PlatformMotion",
    "PolynomialPlatform",
    "PolynomialTrajectory",
    "SoftMotion",
    "Unicycle",
    "feasible_paper_platform",
    "poly3",
    "poly5",
    "poly7",
    "published_platform",
    "soft_motion",
]
