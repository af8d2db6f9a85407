"""The loaded robot: its two Pinocchio models, drive geometry, joint kinds, units and limits.

:func:`mobman.robot.robot.load_robot` builds it; this module only holds the data and the small API the rest of
mobman reads it through (``joint_kind``, ``axis_kind``, ``actuator_units``, ``actuator_limits``,
``with_limits``, ``full_state``). Every other module asks these for a joint's kind, units and limits.

Limits: one rule for "no limit". A velocity or effort limit that the URDF does not give, or gives as zero,
negative or not finite, is none (inf). A position limit is none where Pinocchio has no bound (its
+-1.79e308) and for the whole range where lower >= upper (urdfdom reads an absent lower or upper as 0, so
a joint that gives neither has lower = upper = 0: no range); a driven wheel turns freely. A scenario's
``[limits]`` table gives or overrides any of them per actuator (:meth:`Robot.with_limits`).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import Wheel
from mobman.errors import RobotError
from mobman.robot.paper_parameters import PaperParameters
from mobman.robot.units import ANGULAR as ANGULAR  # re-exported: a Robot's units are asked of it
from mobman.robot.units import AXIS_KINDS as AXIS_KINDS
from mobman.robot.units import LINEAR as LINEAR
from mobman.robot.units import ROOT_UNITS as ROOT_UNITS
from mobman.robot.units import Units, units_of

ROOT_JOINT = "root_joint"

JOINT_KINDS = ("revolute", "prismatic", "continuous wheel", "passive", "locked caster")
"""What :meth:`Robot.joint_kind` returns for a URDF joint (the root joint is "planar root")."""


NO_BOUND = 1e300
"""Pinocchio's "no position limit" is +-1.79e308 (the largest double); a bound beyond this magnitude is none."""
LIMIT_NAMES = ("lower", "upper", "velocity", "effort")
"""The limits of one actuator, as :class:`ActuatorLimits` and a scenario's ``[limits]`` table name them."""


def rating(value: float) -> float:
    """A velocity or effort limit by the one rule: a positive finite value, else none (inf)."""
    value = float(value)
    return value if math.isfinite(value) and value > 0 else math.inf


def position_range(lower: float, upper: float) -> tuple[float, float]:
    """Position bounds by the one rule: (-inf, inf) for a bound Pinocchio does not have, and for lower >= upper."""
    lower = -math.inf if not lower > -NO_BOUND else float(lower)
    upper = math.inf if not upper < NO_BOUND else float(upper)
    return (lower, upper) if lower < upper else (-math.inf, math.inf)


@dataclass(frozen=True)
class ActuatorLimits:
    """One actuator's limits: position lower/upper [rad or m], velocity [rad/s or m/s], effort [N m or N].

    A limit nobody gives is inf (-inf for lower), by the rule of the module docstring. ``given``: which of
    :data:`LIMIT_NAMES` a scenario's ``[limits]`` table gave (the others are the URDF's).
    """

    lower: float
    upper: float
    velocity: float
    effort: float
    given: tuple[str, ...] = ()

    def source(self, name: str) -> str:
        """Where limit ``name`` comes from: "URDF" or "[limits]" (a scenario's table)."""
        return "[limits]" if name in self.given else "URDF"


@dataclass(frozen=True)
class GivenLimits:
    """Limits given beside the URDF's for one actuator (a scenario's ``[limits]`` table); None: the URDF's.

    Units are the actuator's: lower, upper [rad or m], velocity [rad/s or m/s], effort [N m or N].
    """

    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    effort: float | None = None

    def items(self) -> tuple[tuple[str, float], ...]:
        """The limits given, as (name, value) in :data:`LIMIT_NAMES` order."""
        return tuple((k, float(v)) for k in LIMIT_NAMES if (v := getattr(self, k)) is not None)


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
        track_source: where the track came from.
        suspension: the joints found between the root link and a driven wheel (passive without being named).
        wheels_rule: how the driven wheels were chosen ("given", "found by the wheel rule").
        contacts: the ground contacts declared besides the wheels (link names or (x, y) [m]); None: find them.
        notes: warnings about the description found while loading (a guessed radius...), one line each.
        given_limits: (actuator, :class:`GivenLimits`) beside the URDF's (:meth:`with_limits`), in actuator order.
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
    track_source: str = ""
    suspension: tuple[str, ...] = ()
    wheels_rule: str = "given"
    contacts: tuple[str | tuple[float, float], ...] | None = None
    notes: tuple[str, ...] = ()
    given_limits: tuple[tuple[str, GivenLimits], ...] = ()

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

    def axis_kind(self, name: str) -> str:
        """How actuator ``name`` moves: "revolute", "prismatic" or "continuous" (a driven wheel)."""
        if name not in self.actuators:
            raise RobotError(f"{self.name} has no actuator {name!r}{name_hint(name, self.actuators)}")
        kind = self.joint_kind(name)
        return "continuous" if kind.startswith("continuous") else kind

    def actuator_units(self, name: str) -> Units:
        """Units of an actuator's position, velocity, acceleration, jerk, effort: :data:`ANGULAR` or :data:`LINEAR`."""
        return units_of(self.axis_kind(name))

    def actuator_limits(self, name: str) -> ActuatorLimits:
        """An actuator's position, velocity and effort limits: the URDF's by the one rule, then the given ones."""
        kind = self.axis_kind(name)
        model = self.model
        joint = model.joints[model.getJointId(name)]
        if kind == "continuous":
            lower, upper = -math.inf, math.inf
        else:
            lower, upper = position_range(model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q])
        values = {"lower": lower, "upper": upper, "velocity": rating(model.velocityLimit[joint.idx_v]),
                  "effort": rating(model.effortLimit[joint.idx_v])}  # fmt: skip
        given = dict(self.given_limits).get(name)
        items = given.items() if given is not None else ()
        values.update(items)
        return ActuatorLimits(**values, given=tuple(k for k, _ in items))

    def with_limits(self, limits: Mapping[str, GivenLimits]) -> Robot:
        """This robot with ``limits`` given per actuator beside (over) the URDF's, after any given before.

        Every value is checked: velocity and effort positive and finite, lower and upper finite with
        lower < upper (the other bound from the URDF when only one is given), none for a driven wheel. Errors
        are :class:`RobotError` naming the robot and the actuator (for an unknown one) or starting with the
        actuator's name, then the limit and the value.
        """
        merged = dict(self.given_limits)
        for name, given in limits.items():
            if name not in self.actuators:
                kind = dict(self.joint_kinds).get(name)
                why = f": it is {'a ' if kind == 'locked caster' else ''}{kind}, not an actuator" if kind else ""
                raise RobotError(f"{self.name} has no actuator {name!r}{why or name_hint(name, self.actuators)}")
            if not isinstance(given, GivenLimits):
                raise RobotError(f"the limits of {name!r} must be GivenLimits, got {type(given).__name__}")
            before = merged.get(name, GivenLimits())
            merged[name] = GivenLimits(**{k: v for k, v in (*before.items(), *given.items())})
            self._check_given(name, given)
        order = {name: k for k, name in enumerate(self.actuators)}
        robot = replace(self, given_limits=tuple(sorted(merged.items(), key=lambda item: order[item[0]])))
        for name in limits:
            lim = robot.actuator_limits(name)
            if not lim.lower < lim.upper:
                unit = self.actuator_units(name).position
                raise RobotError(
                    f"{name}: its lower limit {lim.lower:g} {unit} ({lim.source('lower')}) is not below its upper "
                    f"limit {lim.upper:g} {unit} ({lim.source('upper')})"
                )
        return robot

    def _check_given(self, name: str, given: GivenLimits) -> None:
        units = self.actuator_units(name)
        unit = {"lower": units.position, "upper": units.position, "velocity": units.velocity, "effort": units.effort}
        for key, value in given.items():
            if key in ("lower", "upper") and self.axis_kind(name) == "continuous":
                raise RobotError(f"{name} is a driven wheel: it turns freely, it has no {key} position limit")
            if not math.isfinite(value) or (key in ("velocity", "effort") and not value > 0):
                what = "a positive finite" if key in ("velocity", "effort") else "a finite"
                raise RobotError(f"{name}: the {key} limit must be {what} number [{unit[key]}], got {value!r}")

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
