"""mobman: dynamics and jerk-bounded trajectory planning of non-holonomic mobile manipulators.

The public names below are imported when first used (PEP 562), so that
``import mobman`` and the command line start without loading Pinocchio,
SciPy or matplotlib until they are needed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mobman import _lazy
from mobman.version import __version__

_lazy.install()

__getattr__, __dir__, __all__ = _lazy.exports(
    __name__,
    {
        "mobman.dynamics.inverse": "TorqueResult paper_torques torques wheel_torques",
        "mobman.errors": (
            "BudgetError DependencyError DynamicsError LimitError MobmanError MobmanWarning NonFiniteError "
            "OutputError ResultFileError RobotError ScenarioError SimulationError SingularKinematicsError "
            "SlipError SlipWarning TrajectoryError ViewerError"
        ),
        "mobman.files.results": "read_result",
        "mobman.files.scenario": "Scenario load_scenario",
        "mobman.motion": "JointMotions Motion sample_motion time_grid",
        "mobman.paper.study": "PaperStudy run_paper_study",
        "mobman.robot.paper_parameters": "PAPER PaperParameters",
        "mobman.robot.robot": "Robot load_robot",
        "mobman.simulation.forward": "Simulation SimulationOptions simulate",
        "mobman.trajectories": (
            "HeadingAlongPath HeadingFromConstraint PolynomialPlatform PolynomialTrajectory SoftMotion "
            "Unicycle WaypointPath feasible_paper_platform poly3 poly5 poly7 published_platform soft_motion"
        ),
    },
)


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
