"""mobman: dynamics and jerk-bounded trajectory planning of non-holonomic mobile manipulators.

The public names below are imported when first used (PEP 562), so that
``import mobman`` and the command line start without loading Pinocchio,
SciPy or matplotlib until they are needed.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from mobman import _lazy
from mobman.version import __version__

_lazy.install()

_EXPORTS = {
    "PAPER": "mobman.robot.paper_parameters",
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
    "PaperParameters": "mobman.robot.paper_parameters",
    "PaperStudy": "mobman.paper.study",
    "PolynomialPlatform": "mobman.trajectories",
    "PolynomialTrajectory": "mobman.trajectories",
    "ResultFileError": "mobman.errors",
    "Robot": "mobman.robot.robot",
    "RobotError": "mobman.errors",
    "Scenario": "mobman.files.scenario",
    "ScenarioError": "mobman.errors",
    "Simulation": "mobman.simulation.forward",
    "SimulationError": "mobman.errors",
    "SimulationOptions": "mobman.simulation.forward",
    "SingularKinematicsError": "mobman.errors",
    "SlipError": "mobman.errors",
    "SlipWarning": "mobman.errors",
    "SoftMotion": "mobman.trajectories",
    "TorqueResult": "mobman.dynamics.inverse",
    "TrajectoryError": "mobman.errors",
    "Unicycle": "mobman.trajectories",
    "ViewerError": "mobman.errors",
    "WaypointPath": "mobman.trajectories",
    "feasible_paper_platform": "mobman.trajectories",
    "load_robot": "mobman.robot.robot",
    "load_scenario": "mobman.files.scenario",
    "poly3": "mobman.trajectories",
    "poly5": "mobman.trajectories",
    "poly7": "mobman.trajectories",
    "paper_torques": "mobman.dynamics.inverse",
    "published_platform": "mobman.trajectories",
    "read_result": "mobman.files.results",
    "run_paper_study": "mobman.paper.study",
    "sample_motion": "mobman.motion",
    "simulate": "mobman.simulation.forward",
    "soft_motion": "mobman.trajectories",
    "time_grid": "mobman.motion",
    "torques": "mobman.dynamics.inverse",
    "wheel_torques": "mobman.dynamics.inverse",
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
    from mobman.dynamics.inverse import TorqueResult, paper_torques, torques, wheel_torques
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
    from mobman.files.results import read_result
    from mobman.files.scenario import Scenario, load_scenario
    from mobman.motion import JointMotions, Motion, sample_motion, time_grid
    from mobman.paper.study import PaperStudy, run_paper_study
    from mobman.robot.paper_parameters import PAPER, PaperParameters
    from mobman.robot.robot import Robot, load_robot
    from mobman.simulation.forward import Simulation, SimulationOptions, simulate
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
