"""Dynamics over whole motions: torques(), the one door, and the paper's formulation (a).

The names below keep ``from mobman.dynamics import ...`` of 0.1 working; they are
imported when first used (PEP 562).
"""

from mobman._lazy import exports

_EXPORTS = {
    "DynamicsError": "mobman.dynamics.inverse",
    "FORMULATIONS": "mobman.dynamics.inverse",
    "Motion": "mobman.dynamics.inverse",
    "NonFiniteError": "mobman.dynamics.inverse",
    "PaperActuation": "mobman.dynamics.inverse",
    "PaperConstraint": "mobman.dynamics.inverse",
    "ROOT_JOINT": "mobman.dynamics.inverse",
    "Robot": "mobman.dynamics.inverse",
    "TorqueResult": "mobman.dynamics.inverse",
    "end_effector_positions": "mobman.dynamics.inverse",
    "frame_positions": "mobman.dynamics.inverse",
    "paper_formulation": "mobman.dynamics.inverse",
    "paper_torques": "mobman.dynamics.inverse",
    "torques": "mobman.dynamics.inverse",
    "wheel_accelerations": "mobman.dynamics.inverse",
    "wheel_angles": "mobman.dynamics.inverse",
    "wheel_rates": "mobman.dynamics.inverse",
    "wheel_solution": "mobman.dynamics.inverse",
    "wheel_torques": "mobman.dynamics.inverse",
    "wheels_have_inertia": "mobman.dynamics.inverse",
}

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
