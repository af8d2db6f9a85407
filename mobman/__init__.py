"""mobman: dynamics and jerk-bounded trajectory planning of non-holonomic mobile manipulators."""

from mobman.dynamics import TorqueResult, paper_torques, torques, wheel_torques
from mobman.errors import (
    MobmanError,
    MobmanWarning,
    OutputError,
    RobotError,
    ScenarioError,
    SingularKinematicsError,
    SlipError,
    TrajectoryError,
)
from mobman.motion import Motion, sample_motion, time_grid
from mobman.parameters import PAPER, PaperParameters
from mobman.robot import Robot, load_robot
from mobman.scenario import Scenario, load_scenario
from mobman.simulation import Simulation, SimulationOptions, simulate
from mobman.study import PaperStudy, run_paper_study
from mobman.trajectories import (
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

__version__ = "0.1.0"

__all__ = [
    "PAPER",
    "HeadingFromConstraint",
    "MobmanError",
    "MobmanWarning",
    "Motion",
    "OutputError",
    "PaperParameters",
    "PaperStudy",
    "PolynomialPlatform",
    "PolynomialTrajectory",
    "Robot",
    "RobotError",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "SimulationOptions",
    "SingularKinematicsError",
    "SlipError",
    "SoftMotion",
    "TorqueResult",
    "TrajectoryError",
    "Unicycle",
    "WaypointPath",
    "feasible_paper_platform",
    "load_robot",
    "load_scenario",
    "paper_torques",
    "poly3",
    "poly5",
    "poly7",
    "published_platform",
    "run_paper_study",
    "sample_motion",
    "simulate",
    "soft_motion",
    "time_grid",
    "torques",
    "wheel_torques",
]
