"""Dynamics over whole motions: torques(), the one door, and the paper's formulation (a).

Its public names are imported when first used (:mod:`mobman._lazy`)."""

from mobman._lazy import exports

_NAMES = (
    "FORMULATIONS TorqueResult end_effector_positions paper_formulation paper_torques torques wheel_solution "
    "wheel_torques wheels_have_inertia"
)
__getattr__, __dir__, __all__ = exports(__name__, {"mobman.dynamics.inverse": _NAMES})
