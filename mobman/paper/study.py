"""The paper's study: both joint trajectories on the paper's platform motion.

Total time 3.5 s. Both joints move 0 -> 0.5 rad, once by time-optimal soft
motion (J_max = 0.5 rad/s^3, A_max = 0.75 rad/s^2, V_max = 1 rad/s: 3.1748 s,
then at rest) and once by the seventh-order polynomial of Eq. (18)/(19) over
[0, 3.5] s with jerk 0.5 rad/s^3 at both ends. The platform follows either
the published x_F = y_F = 0.1 t, phi = 0.15 t^2 (which violates the no-slip
constraint) or the feasible variant with phi integrated from Eq. (1).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from mobman.analysis.verdicts import SLIP_TOLERANCE as SLIP_TOLERANCE  # [m/s] the study's slip verdict is mobman's
from mobman.dynamics.inverse import TorqueResult, paper_torques
from mobman.errors import SlipWarning, TrajectoryError
from mobman.memory import check_motion
from mobman.motion import MAX_SAMPLES, sample_motion, time_grid
from mobman.robot.robot import Robot, load_robot
from mobman.trajectories import (
    PlatformMotion,
    PolynomialTrajectory,
    SoftMotion,
    feasible_paper_platform,
    poly7,
    published_platform,
    soft_motion,
)

TOTAL_TIME = 3.5  # [s]
JOINT_GOAL = 0.5  # [rad], both joints from 0
JMAX, AMAX, VMAX = 0.5, 0.75, 1.0  # soft-motion limits [rad/s^3, rad/s^2, rad/s]
POLY7_BOUNDARY_JERK = 0.5  # [rad/s^3] at both ends
PLATFORMS = ("published", "feasible")


@dataclass(frozen=True)
class PaperStudy:
    """Results of the paper's study.

    Attributes:
        platform: "published" or "feasible".
        dt: time step [s].
        results: "soft_motion" and "poly7" torque results.
        durations: each joint trajectory's own duration [s].
    """

    platform: str
    dt: float
    results: dict[str, TorqueResult]
    durations: dict[str, float]


def run_paper_study(
    dt: float = 0.01, platform: str = "published", robot: Robot | None = None, max_samples: int | None = None
) -> PaperStudy:
    """Run the study; warns with :class:`SlipWarning` when the platform motion slips."""
    if platform not in PLATFORMS:
        raise TrajectoryError(f"unknown platform motion {platform!r}; choose one of {', '.join(PLATFORMS)}")
    robot = load_robot() if robot is None else robot
    t = time_grid(TOTAL_TIME, dt, MAX_SAMPLES if max_samples is None else max_samples)
    check_motion(len(t), robot.model.nv, robot.name)
    n = len(robot.arm_joints)
    base: PlatformMotion
    if platform == "published":
        base = published_platform()
    else:
        base = feasible_paper_platform(robot.reference_offset, (0.0, TOTAL_TIME))
    zeros, goal = np.zeros(n), np.full(n, JOINT_GOAL)
    jerk = np.full(n, POLY7_BOUNDARY_JERK)
    joints: dict[str, SoftMotion | PolynomialTrajectory] = {
        "soft_motion": soft_motion(zeros, goal, jmax=JMAX, amax=AMAX, vmax=VMAX),
        "poly7": poly7(0.0, TOTAL_TIME, (zeros, zeros, zeros, jerk), (goal, zeros, zeros, jerk)),
    }
    results = {name: paper_torques(robot, sample_motion(base, traj, t)) for name, traj in joints.items()}
    residual, at = results["soft_motion"].max_residual
    if residual > SLIP_TOLERANCE:
        warnings.warn(
            f"the {platform} platform motion violates the no-slip constraint (Eq. (1)): "
            f"largest residual {residual:.4g} m/s at t={at:.2f} s, so the wheels would have to slip sideways; "
            "use --platform feasible for a motion the wheels can follow",
            SlipWarning,
            stacklevel=2,
        )
    durations = {name: float(traj.duration) for name, traj in joints.items()}
    return PaperStudy(platform=platform, dt=dt, results=results, durations=durations)


def actuator_labels(n_arm: int) -> tuple[str, ...]:
    return ("tau_l", "tau_r", *(f"tau_{i + 1}" for i in range(n_arm)))


@dataclass(frozen=True)
class ActuatorSummary:
    """Peak and RMS torque of one actuator along one trajectory [N m], the peak's time [s]."""

    trajectory: str
    duration: float
    actuator: str
    peak: float
    peak_time: float
    rms: float


def summary_rows(study: PaperStudy) -> list[ActuatorSummary]:
    """One row per trajectory and actuator."""
    rows = []
    for name, res in study.results.items():
        for k, label in enumerate(actuator_labels(res.tau.shape[1] - 2)):
            col = res.tau[:, k]
            i = int(np.argmax(np.abs(col)))
            rms = float(np.sqrt(np.mean(col**2)))
            rows.append(
                ActuatorSummary(name, study.durations[name], label, float(abs(col[i])), float(res.motion.t[i]), rms)
            )
    return rows


def summary_table(study: PaperStudy) -> str:
    """Peak (with its time) and RMS torque per actuator for both trajectories, as text."""
    lines = [
        f"{'trajectory':<12} {'duration [s]':>12} {'actuator':<8} {'peak |tau| [N m]':>17} "
        f"{'at t [s]':>9} {'RMS [N m]':>10}"
    ]
    previous = None
    for row in summary_rows(study):
        lead = f"{'':<12} {'':>12}" if row.trajectory == previous else f"{row.trajectory:<12} {row.duration:>12.4f}"
        previous = row.trajectory
        lines.append(f"{lead} {row.actuator:<8} {row.peak:>17.4f} {row.peak_time:>9.2f} {row.rms:>10.4f}")
    return "\n".join(lines)
