"""The loaded robot: its two Pinocchio models, drive geometry, joint kinds, units and limits.

:func:`mobman.robot.robot.load_robot` builds it; this module only holds the data and the small API the rest of
mobman reads it through (``joint_kind``, ``actuator_units``, ``actuator_limits``, ``full_state``).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import Wheel
from mobman.errors import RobotError
from mobman.robot.paper_parameters import PaperParameters

ROOT_JOINT = "root_joint"

JOINT_KINDS = ("revolute", "prismatic", "continuous wheel", "passive", "locked caster")
"""What :meth:`Robot.joint_kind` returns for a URDF joint (the root joint is "planar root")."""


@dataclass(frozen=True)
class Units:
    """SI units of a coordinate and of what acts along it, as text ("rad", "N m"...)."""

    position: str
    velocity: str
    acceleration: str
    jerk: str
    effort: str


ANGULAR = Units("rad", "rad/s", "rad/s^2", "rad/s^3", "N m")
LINEAR = Units("m", "m/s", "m/s^2", "m/s^3", "N")
ROOT_UNITS = {"x_F": LINEAR, "y_F": LINEAR, "phi": ANGULAR}
"""Units of the root joint's three coordinates (x_F, y_F, phi); effort is the generalised force."""


@dataclass(frozen=True)
class ActuatorLimits:
    """One actuator's URDF limits: position lower/upper [rad or m], velocity [rad/s or m/s], effort [N m or N].

    A limit the URDF does not give (or gives as 0 for velocity or effort) is inf (-inf for lower).
    """

    lower: float
    upper: float
    velocity: float
    effort: float


def planar_root_joint() -> pin.JointModelComposite:
    """Root joint with world-frame coordinates (x, y, phi): PX + PY + RZ."""
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    return root


@dataclass(frozen=True)
class Robot:
    """A differential-drive mobile manipulator loaded into Pinocchio.

    Attributes:
        name: the URDF's robot name.
        urdf: the URDF text the models are built from (with the reference link when one was added).
        model: all joints but the locked ones, wheels included (formulation (b)).
        reduced_model: wheels locked; q = [x_F, y_F, phi, arm joints...] (formulation (a)).
        wheels: left then right driven wheel (joint name, radius [m]).
        track: distance between the wheel contact points b [m].
        reference_offset: l_G, how far F lies ahead of the wheel axle's midpoint [m].
        arm_joints: the actuated joints other than the wheels, in model order.
        end_effector: name of the end-effector frame.
        params: the paper's parameters when this is the paper's robot.
        source: where the URDF came from (a normalised path, or a description).
        package_dirs: where ``package://`` mesh paths are looked up (for the viewer).
        loaded_as: what :func:`mobman.robot.robot.load_robot` was given ("paper", an example name, a path).
        options: the keyword arguments it was given (a result file's sidecar keeps them to reload the robot).
        payloads: the bodies :func:`mobman.robot.payload.attach_payload` added (mass, link, com, inertia), in order.
        joint_kinds: (joint name, kind of :data:`JOINT_KINDS`) for every non-fixed URDF joint, in file order.
        passive: the joints named passive (locked, never actuators).
        end_effector_rule: how the end effector was chosen (for ``mobman info``).
        wheel_radius_source: where the wheel radius came from.
        root_link: the URDF's root link.
    """

    name: str
    urdf: str
    model: pin.Model
    reduced_model: pin.Model
    wheels: tuple[Wheel, Wheel]
    track: float
    reference_offset: float
    arm_joints: tuple[str, ...]
    end_effector: str
    params: PaperParameters | None = None
    source: str = "the paper's tables"
    package_dirs: tuple[str, ...] = ()
    joint_kinds: tuple[tuple[str, str], ...] = ()
    passive: tuple[str, ...] = ()
    end_effector_rule: str = "given"
    wheel_radius_source: str = ""
    root_link: str = "base_link"
    loaded_as: str = "paper"
    options: tuple[tuple[str, object], ...] = ()
    payloads: tuple[dict[str, object], ...] = ()

    @property
    def actuators(self) -> tuple[str, ...]:
        """Actuator names: left wheel, right wheel, then the arm joints."""
        return (self.wheels[0].joint, self.wheels[1].joint, *self.arm_joints)

    @property
    def locked(self) -> tuple[str, ...]:
        """Joints locked in both models: the passive ones and the casters."""
        return tuple(name for name, kind in self.joint_kinds if kind in ("passive", "locked caster"))

    def joint_kind(self, name: str) -> str:
        """ "revolute", "prismatic", "continuous wheel", "passive", "locked caster", or "planar root"."""
        if name == ROOT_JOINT:
            return "planar root"
        for joint, kind in self.joint_kinds:
            if joint == name:
                return kind
        raise RobotError(f"{self.name} has no joint {name!r}{name_hint(name, [j for j, _ in self.joint_kinds])}")

    def actuator_units(self, name: str) -> Units:
        """Units of an actuator's position, velocity, acceleration, jerk, effort: :data:`ANGULAR` or :data:`LINEAR`."""
        if name not in self.actuators:
            raise RobotError(f"{self.name} has no actuator {name!r}{name_hint(name, self.actuators)}")
        return LINEAR if self.joint_kind(name) == "prismatic" else ANGULAR

    def actuator_limits(self, name: str) -> ActuatorLimits:
        """The URDF's position, velocity and effort limits of an actuator (inf where none)."""
        if name not in self.actuators:
            raise RobotError(f"{self.name} has no actuator {name!r}{name_hint(name, self.actuators)}")
        model = self.model
        joint = model.joints[model.getJointId(name)]
        velocity, effort = float(model.velocityLimit[joint.idx_v]), float(model.effortLimit[joint.idx_v])
        if self.joint_kind(name) == "continuous wheel":
            lower, upper = -math.inf, math.inf
        else:
            lower, upper = float(model.lowerPositionLimit[joint.idx_q]), float(model.upperPositionLimit[joint.idx_q])
            lower, upper = (-math.inf if lower <= -1e300 else lower), (math.inf if upper >= 1e300 else upper)
        return ActuatorLimits(lower, upper, velocity if velocity > 0 else math.inf, effort if effort > 0 else math.inf)

    def full_state(
        self,
        q: NDArray[np.float64],
        v: NDArray[np.float64],
        a: NDArray[np.float64],
        wheel_angle: NDArray[np.float64],
        wheel_rate: NDArray[np.float64],
        wheel_acc: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Map reduced states (N, 3 + n_arm) and wheel states (N, 2) to ``model``'s (q, v, a)."""
        n = q.shape[0]
        qf = np.empty((n, self.model.nq))
        vf = np.empty((n, self.model.nv))
        af = np.empty((n, self.model.nv))
        qf[:, :3], vf[:, :3], af[:, :3] = q[:, :3], v[:, :3], a[:, :3]  # the root joint comes first in both
        for name in self.arm_joints:
            src = self.reduced_model.joints[self.reduced_model.getJointId(name)]
            dst = self.model.joints[self.model.getJointId(name)]
            qf[:, dst.idx_q], vf[:, dst.idx_v], af[:, dst.idx_v] = q[:, src.idx_q], v[:, src.idx_v], a[:, src.idx_v]
        for side, wheel in enumerate(self.wheels):
            j = self.model.joints[self.model.getJointId(wheel.joint)]
            qf[:, j.idx_q] = np.cos(wheel_angle[:, side])
            qf[:, j.idx_q + 1] = np.sin(wheel_angle[:, side])
            vf[:, j.idx_v] = wheel_rate[:, side]
            af[:, j.idx_v] = wheel_acc[:, side]
        return qf, vf, af


def name_hint(name: str, choices: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, list(choices), n=1)
    return f"; did you mean {close[0]!r}?" if close else ""
