"""Retiming a path: the fastest time law under the motors' limits, and the jerk-bounded uniform scaling.

See :func:`retime` (TOPP-RA over a grid) and :func:`scale_uniformly` (q(k t), the soft-motion shape kept).
Assumptions: a rigid robot on flat ground (the dynamics of Eq. (14)), the geometric path as given (a
scenario's motion with s = its time; only the time law changes), effort and velocity limits constant
(not functions of speed, as the URDF gives them), wheels that do not slip.
"""

from mobman.retime.limits import RetimeLimits, urdf_limits
from mobman.retime.optimal import LimitSegment, Retiming, retime
from mobman.retime.path import GeometricPath, PathCoefficients, path_coefficients
from mobman.retime.reachability import Reachability, RetimeError, solve_reachability
from mobman.retime.scaling import UniformScaling, scale_uniformly, smoothness

__all__ = [
    "GeometricPath",
    "LimitSegment",
    "PathCoefficients",
    "Reachability",
    "RetimeError",
    "RetimeLimits",
    "Retiming",
    "UniformScaling",
    "path_coefficients",
    "solve_reachability",
    "retime",
    "scale_uniformly",
    "smoothness",
    "urdf_limits",
]
