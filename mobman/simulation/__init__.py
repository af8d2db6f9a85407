"""Forward simulation of efforts, PD tracking, and the replay of result files.

Its public names are imported when first used (:mod:`mobman._lazy`)."""

from mobman._lazy import exports

_NAMES = (
    "Arr Feedback METHODS MIN_RTOL PROJECTION_FACTOR Simulation SimulationOptions TorqueInput "
    "check_commutative effort_limits simulate"
)
__getattr__, __dir__, __all__ = exports(
    __name__, {"mobman.simulation.forward": _NAMES, "mobman.simulation.base_forward": "require_ideal simulate_base"}
)
