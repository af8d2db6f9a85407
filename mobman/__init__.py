"""mobman: dynamics and jerk-bounded trajectory planning of non-holonomic mobile manipulators.

The public names below are imported when first used (PEP 562), so that
``import mobman`` and the command line start without loading Pinocchio,
SciPy or matplotlib until they are needed.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_EXPORTS = {
    "PAPER": "mobman.parameters",
    "BudgetError": "mobman.errors",
    "DependencyError": "mobman.errors",
    "DynamicsError": "mobman.errors",
    "HeadingAlongPath": "mobman.trajectories",
    "HeadingFromConstraint": "mobman.trajectories",
    "JointMotions": "mobman.motion",
    "LimitError": "mobman.errors",
    "MobmanError": "mobman.errors",
    "MobmanWarning": "mobman.errors",
    "Motion": "mobman.motion",
    "NonFiniteError": "mobman.errors",
    "OutputError": "mobman.errors",
    "PaperParameters": "mobman.parameters",
    "PaperStudy": "mobman.study",
    "PolynomialPlatform": "mobman.trajectories",
    "PolynomialTrajectory": "mobman.trajectories",
    "ResultFileError": "mobman.errors",
    "Robot": "mobman.robot",
    "RobotError": "mobman.errors",
    "Scenario": "mobman.scenario",
    "ScenarioError": "mobman.errors",
    "Simulation": "mobman.simulation",
    "SimulationError": "mobman.errors",
    "SimulationOptions": "mobman.simulation",
    "SingularKinematicsError": "mobman.errors",
    "SlipError": "mobman.errors",
    "SlipWarning": "mobman.errors",
    "SoftMotion": "mobman.trajectories",
    "TorqueResult": "mobman.dynamics",
    "TrajectoryError": "mobman.errors",
    "Unicycle": "mobman.trajectories",
    "ViewerError": "mobman.errors",
    "WaypointPath": "mobman.trajectories",
    "feasible_paper_platform": "mobman.trajectories",
    "load_robot": "mobman.robot",
    "load_scenario": "mobman.scenario",
    "poly3": "mobman.trajectories",
    "poly5": "mobman.trajectories",
    "poly7": "mobman.trajectories",
    "paper_torques": "mobman.dynamics",
    "published_platform": "mobman.trajectories",
    "read_result": "mobman.results",
    "run_paper_study": "mobman.study",
    "sample_motion": "mobman.motion",
    "simulate": "mobman.simulation",
    "soft_motion": "mobman.trajectories",
    "time_grid": "mobman.motion",
    "torques": "mobman.dynamics",
    "wheel_torques": "mobman.dynamics",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'mobman' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])


if TYPE_CHECKING:  # for type checkers and IDEs: the same names, imported eagerly
    from mobman.dynamics import TorqueResult, paper_torques, torques, wheel_torques
    from mobman.errors import (
        BudgetError,
        DependencyError,
        DynamicsError,
        LimitError,
        MobmanError,
        MobmanWarning,
        NonFiniteError,
        OutputError,
        ResultFileError,
        RobotError,
        ScenarioError,
        SimulationError,
        SingularKinematicsError,
        SlipError,
        SlipWarning,
        TrajectoryError,
        ViewerError,
    )
    from mobman.motion import JointMotions, Motion, sample_motion, time_grid
    from mobman.parameters import PAPER, PaperParameters
    from mobman.results import read_result
    from mobman.robot import Robot, load_robot
    from mobman.scenario import Scenario, load_scenario
    from mobman.simulation import Simulation, SimulationOptions, simulate
    from mobman.study import PaperStudy, run_paper_study
    from mobman.trajectories import (
        HeadingAlongPath,
        HeadingFromConstraint,
        PolynomialPlatform,
        PolynomialTrajectory,
        SoftMotion,
        Unicycle,
        WaypointPath,
        feasible_paper_platform,
        poly3,
        poly5,
        poly7,
        published_platform,
        soft_motion,
    )
