"""Forward simulation of efforts, PD tracking, and the replay of result files.

The names below keep ``from mobman.simulation import ...`` of 0.1 working; they are
imported when first used (PEP 562).
"""

from mobman._lazy import exports

_EXPORTS = {
    "Arr": "mobman.simulation.forward",
    "Feedback": "mobman.simulation.forward",
    "METHODS": "mobman.simulation.forward",
    "MIN_RTOL": "mobman.simulation.forward",
    "PROJECTION_FACTOR": "mobman.simulation.forward",
    "Robot": "mobman.simulation.forward",
    "Simulation": "mobman.simulation.forward",
    "SimulationError": "mobman.simulation.forward",
    "SimulationOptions": "mobman.simulation.forward",
    "TorqueInput": "mobman.simulation.forward",
    "check_commutative": "mobman.simulation.forward",
    "check_times": "mobman.simulation.forward",
    "effort_limits": "mobman.simulation.forward",
    "simulate": "mobman.simulation.forward",
}

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
