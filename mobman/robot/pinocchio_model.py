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
from functools import cached_property

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import ModelError, PlanarRollingConstraint, Wheel
from constraints.planar_wheels import planar_root_joint as planar_root_joint  # the root joint mobman builds
from mobman.errors import RobotError
from mobman.robot.bases import Base
from mobman.robot.frames import FrameChain
from mobman.robot.paper_parameters import PaperParameters
from mobman.robot.skid_friction import SkidFriction
from mobman.robot.units import ANGULAR as ANGULAR  # re-exported: a Robot's units are asked of it
from mobman.robot.units import AXIS_KINDS as AXIS_KINDS
from mobman.robot.units import LINEAR as LINEAR
from mobman.robot.units import ROOT_UNITS as ROOT_UNITS
from mobman.robot.units import Units, units_of

ROOT_JOINT = "root_joint"

JOINT_KINDS = (
    "revolute",
    "prismatic",
    "continuous",
    "continuous wheel",
    "follower",
    "passive",
    "locked caster",
    "steering",
)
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


@dataclass(frozen=True)
class Coupling:
    """A joint moved by another's actuator: q_follower = multiplier * q_leader + offset [rad or m].

    Its velocity and acceleration are the leader's times ``multiplier``; it has no actuator of its own, and
    the leader's actuator carries its effort (Eq. (T1) of :class:`constraints.CoupledActuation`).
    ``source``: "URDF <mimic>" or "couplings" (the load option / scenario key).
    """

    follower: str
    leader: str
    multiplier: float
    offset: float
    source: str


V_EPS = 1e-2
"""[rad/s or m/s] The Coulomb friction's smoothed sign is tanh(v / V_EPS): within 1 % of sign(v) above 2.65 V_EPS
(0.0265 rad/s); a smaller V_EPS makes the forward simulation stiff (the friction's slope f / V_EPS acts as a
damping)."""


def dissipative_efforts(
    damping: NDArray[np.float64], friction: NDArray[np.float64], v: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Efforts [N m or N] a joint's motor spends against its URDF ``<dynamics>``: d v + f tanh(v / V_EPS).

    ``damping`` d [N m s/rad or N s/m] and ``friction`` f [N m or N] per joint, ``v`` (N, n) the joints' rates.
    """
    out = np.tanh(v / V_EPS)
    out *= friction
    if np.any(damping):
        out += damping * v
    return out


@dataclass(frozen=True)
class Robot:
    """A wheeled mobile manipulator loaded into Pinocchio: a differential drive or another base (``base``).

    Attributes:
        name: the URDF's robot name.
        urdf: the URDF text the models are built from (with the reference link when one was added).
        model: all joints but the locked ones, wheels included (formulation (b)).
        reduced_model: wheels locked; q = [x_F, y_F, phi, arm joints...] (formulation (a)).
        wheels: left then right driven wheel (joint name, radius [m]); on another base every ground wheel of
            ``base`` (Swedish ones with their roller angle).
        track: distance between the wheel contact points b [m] (0 on a base that is not a differential drive).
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
        couplings: the joints that follow an actuator (``<mimic>`` or the couplings option), each resolved
            to an actuated leader.
        joint_friction: whether the URDF's joint ``<dynamics damping friction>`` enter the efforts.
        track_source: where the track came from.
        suspension: the joints found between the root link and a driven wheel (passive without being named).
        wheels_rule: how the driven wheels were chosen ("given", "found by the wheel rule").
        contacts: the ground contacts declared besides the wheels (link names or (x, y) [m]); None: find them.
        notes: warnings about the description found while loading (a guessed radius...), one line each.
        given_limits: (actuator, :class:`GivenLimits`) beside the URDF's (:meth:`with_limits`), in actuator order.
        base: the base's kind, wheels and roles (:class:`mobman.robot.bases.Base`); None: a differential drive
            (robots built by hand).
        skid: a skid-steered base's friction coefficients and ICR (:mod:`mobman.robot.skid_friction`), else None.
        reductions: (joint, n) of the URDF's simple transmissions with a mechanical reduction n != 1
            (:attr:`mobman.robot.urdf_tree.UrdfTree.reductions`); efforts and rates stay joint-side.
        coupled_transmissions: joints of transmissions that couple several joints or actuators.
        redundancy: how redundant base motors share the effort (:mod:`mobman.dynamics.redundancy`):
            "minimum_norm" (default) or "minimum_peak".
    """

    name: str
    urdf: str
    model: pin.Model
    reduced_model: pin.Model
    wheels: tuple[Wheel, ...]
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
    couplings: tuple[Coupling, ...] = ()
    joint_friction: bool = True
    track_source: str = ""
    suspension: tuple[str, ...] = ()
    wheels_rule: str = "given"
    contacts: tuple[str | tuple[float, float], ...] | None = None
    notes: tuple[str, ...] = ()
    given_limits: tuple[tuple[str, GivenLimits], ...] = ()
    base: Base | None = None
    skid: SkidFriction | None = None
    reductions: tuple[tuple[str, float], ...] = ()
    coupled_transmissions: tuple[str, ...] = ()
    redundancy: str = "minimum_norm"

    @property
    def base_kind(self) -> str:
        """One of :data:`mobman.robot.bases.BASE_KINDS`."""
        return "differential" if self.base is None else self.base.kind

    @property
    def is_differential(self) -> bool:
        return self.base_kind == "differential"

    @property
    def base_actuators(self) -> tuple[str, ...]:
        """The base's motors: left and right wheel on a differential drive, else :attr:`Base.actuated`."""
        if self.is_differential or self.base is None:
            return (self.wheels[0].joint, self.wheels[1].joint)
        return self.base.actuated

    @property
    def actuators(self) -> tuple[str, ...]:
        """Actuator names: left wheel, right wheel (or the base's motors), then the arm joints."""
        return (*self.base_actuators, *self.arm_joints)

    @property
    def locked(self) -> tuple[str, ...]:
        """Joints locked in both models: the passive ones and the casters."""
        return tuple(name for name, kind in self.joint_kinds if kind in ("passive", "locked caster"))

    @property
    def driven_joints(self) -> tuple[str, ...]:
        """The moving joints besides the root and the wheels, in the reduced model's order: actuated and followers."""
        return tuple(self.reduced_model.names[jid] for jid in range(2, self.reduced_model.njoints))

    def coupling_matrix(self) -> NDArray[np.float64]:
        """C of Eq. (T1): (base motors + driven joints) velocities from the actuators' (len(rows), len(actuators))."""
        rows = (*self.base_actuators, *self.driven_joints)
        out = np.zeros((len(rows), len(self.actuators)))
        for i, name in enumerate(rows):
            column, multiplier, _ = self._source(name)
            out[i, column] = multiplier
        return out

    def _source(self, joint: str) -> tuple[int, float, float]:
        """(actuator index, multiplier, offset) moving ``joint``."""
        for c in self.couplings:
            if c.follower == joint:
                return self.actuators.index(c.leader), c.multiplier, c.offset
        return self.actuators.index(joint), 1.0, 0.0

    @cached_property
    def planar_wheel_rows(self) -> PlanarRollingConstraint | None:
        """The driven wheels' no-slip rows in ``model`` from their geometry (formulation (b)), built once; None
        when a wheel does not hang on the root body (a suspension: then their Jacobians give the rows)."""
        try:
            return PlanarRollingConstraint.from_model(self.model, ROOT_JOINT, self.wheels)
        except ModelError:
            return None

    @cached_property
    def end_effector_chain(self) -> FrameChain:
        """The end-effector frame's chain in ``reduced_model`` (:class:`mobman.robot.frames.FrameChain`), read once."""
        return FrameChain(self.reduced_model, self.end_effector)

    @cached_property
    def full_end_effector_chain(self) -> FrameChain:
        """The end-effector frame's chain in ``model`` (wheels as joints), read once."""
        return FrameChain(self.model, self.end_effector)

    def driven_rates(self, q_dot: NDArray[np.float64]) -> NDArray[np.float64]:
        """Rates of :attr:`driven_joints` (N, k) [rad/s or m/s] from motion rows' rates (N, 3 + n_arm): each
        follower its leader's times the coupling's multiplier (a view of ``q_dot`` where they are its columns)."""
        runs = self._state_maps[id(self.reduced_model)].runs
        rows = np.atleast_2d(np.asarray(q_dot, dtype=float))
        parts = [run.joint_rates(rows) for run in runs]
        return parts[0] if len(parts) == 1 else np.hstack(parts) if parts else np.zeros((len(rows), 0))

    @cached_property
    def _state_maps(self) -> dict[int, _StateMap]:
        """One :class:`_StateMap` per model (``model``, ``reduced_model``), by ``id``, built once."""
        return {id(m): _StateMap.of(self, m) for m in (self.model, self.reduced_model)}

    def _configurations(self, model: pin.Model, q, v, a, rates: bool = True):  # type: ignore[no-untyped-def]
        """Fill ``model``'s root and driven joints from motion rows (N, 3 + n_arm): angles to (cos, sin).

        With ``rates`` False only the configurations are built (the velocities and accelerations are None).
        """
        n, plan = q.shape[0], self._state_maps[id(model)]
        qf = np.zeros((n, model.nq))
        qf[:, :3] = q[:, :3]  # the root joint comes first in both models
        for run in plan.runs:
            if run.q_sin is None:
                qf[:, run.q] = run.joint_values(q)
            else:  # unbounded revolute (a continuous joint): (cos, sin)
                angle = run.joint_values(q)
                qf[:, run.q], qf[:, run.q_sin] = np.cos(angle), np.sin(angle)
        if not rates:
            return qf, None, None
        vf, af = np.zeros((n, model.nv)), np.zeros((n, model.nv))
        for out, x in ((vf, v), (af, a)):
            out[:, :3] = x[:, :3]
            for run in plan.runs:
                out[:, run.v] = run.joint_rates(x)
        return qf, vf, af

    def reduced_state(
        self, q: NDArray[np.float64], v: NDArray[np.float64], a: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Motion rows (N, 3 + n_arm) as ``reduced_model``'s (q, v, a): followers filled, continuous as (cos, sin)."""
        q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
        return self._configurations(self.reduced_model, q, v, a)

    def reduced_configurations(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """``reduced_model`` configurations (N, nq) of motion rows (N, 3 + n_arm)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        return self._configurations(self.reduced_model, q, q, q, rates=False)[0]

    def dissipation(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """URDF damping [N m s/rad or N s/m] and friction [N m or N] of the wheels then the driven joints.

        Zeros when ``joint_friction`` is off. Rows follow :meth:`coupling_matrix`.
        """
        rows = (*self.base_actuators, *self.driven_joints)
        idx = [self.model.joints[self.model.getJointId(n)].idx_v for n in rows]
        scale = 1.0 if self.joint_friction else 0.0
        return scale * np.asarray(self.model.damping)[idx], scale * np.asarray(self.model.friction)[idx]

    def hold_value(self, name: str) -> float:
        """Where an actuator holds when nothing moves it: 0 (its neutral value) clamped into its position limits."""
        lim = self.actuator_limits(name)
        return float(min(max(0.0, lim.lower), lim.upper))

    def joint_kind(self, name: str) -> str:
        """One of :data:`JOINT_KINDS`, or "planar root"."""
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
        if kind == "steering":
            return "continuous" if self.model.joints[self.model.getJointId(name)].nq == 2 else "revolute"
        return "continuous" if kind.startswith("continuous") else kind

    def actuator_units(self, name: str) -> Units:
        """Units of an actuator's position, velocity, acceleration, jerk, effort: :data:`ANGULAR` or :data:`LINEAR`."""
        return units_of(self.axis_kind(name))

    def actuator_limits(self, name: str) -> ActuatorLimits:
        """An actuator's position, velocity and effort limits: the URDF's by the one rule, then the given ones."""
        kind = self.axis_kind(name)
        model = self.model
        joint = model.joints[model.getJointId(name)]
        lower, upper, velocity = self._joint_limits(name)
        effort = rating(model.effortLimit[joint.idx_v])
        for c in self.couplings:  # a follower's position and velocity limits bound its leader's too
            if c.leader != name or c.multiplier == 0:
                continue
            f_lower, f_upper, f_velocity = self._joint_limits(c.follower)
            ends = sorted(((f_lower - c.offset) / c.multiplier, (f_upper - c.offset) / c.multiplier))
            lower, upper = max(lower, ends[0]), min(upper, ends[1])
            velocity = min(velocity, f_velocity / abs(c.multiplier))
        if kind == "continuous":
            lower, upper = -math.inf, math.inf
        values = {"lower": lower, "upper": upper, "velocity": velocity, "effort": effort}
        given = dict(self.given_limits).get(name)
        items = given.items() if given is not None else ()
        values.update(items)
        return ActuatorLimits(**values, given=tuple(k for k, _ in items))

    def _joint_limits(self, name: str) -> tuple[float, float, float]:
        """A joint's own position and velocity limits by the one rule (a continuous joint has no position limit)."""
        model = self.model
        joint = model.joints[model.getJointId(name)]
        velocity = rating(model.velocityLimit[joint.idx_v])
        if self.joint_kind(name) in ("continuous wheel", "continuous") or joint.nq == 2:
            return -math.inf, math.inf, velocity
        lower, upper = position_range(model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q])
        return lower, upper, velocity

    def unlimited_actuators(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """The actuators whose URDF gives no effort limit, and those with no velocity limit (missing or 0)."""
        checks = [(name, self.actuator_limits(name)) for name in self.actuators]
        return (tuple(n for n, lim in checks if math.isinf(lim.effort)),
                tuple(n for n, lim in checks if math.isinf(lim.velocity)))  # fmt: skip

    def lockable(self, names: Sequence[str]) -> bool:
        """Whether any of the actuators ``names`` could be named passive (locked): one that is not a base motor (a
        wheel's motor drives the base: naming it passive is refused)."""
        return any(name not in self.base_actuators for name in names)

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
        """Map motion rows (N, 3 + n_arm) and wheel states (N, k) to ``model``'s (q, v, a).

        k columns: left and right wheel on a differential drive, else :attr:`base_joints` (every wheel, then every
        steering joint) [rad, rad/s, rad/s^2]. Followers take their leader's motion through their coupling;
        continuous joints are stored as (cos, sin).
        """
        qf, vf, af = self._configurations(self.model, q, v, a)
        bounded, q_bounded, unbounded, q_cos, idx_v = self._base_map
        qf[:, q_bounded] = wheel_angle[:, bounded]
        if unbounded.size:
            turned = wheel_angle[:, unbounded]
            qf[:, q_cos], qf[:, q_cos + 1] = np.cos(turned), np.sin(turned)
        vf[:, idx_v], af[:, idx_v] = wheel_rate, wheel_acc
        return qf, vf, af

    @cached_property
    def _base_map(self) -> tuple[NDArray[np.intp], ...]:
        """:attr:`base_joints` in ``model``: (columns stored as an angle, their q indices, columns stored as
        (cos, sin), their q indices, every column's v index), for :meth:`full_state`."""
        joints = [self.model.joints[self.model.getJointId(name)] for name in self.base_joints]
        two = np.array([j.nq == 2 for j in joints], dtype=bool)
        q = np.array([j.idx_q for j in joints], dtype=np.intp)
        v = np.array([j.idx_v for j in joints], dtype=np.intp)
        return np.flatnonzero(~two), q[~two], np.flatnonzero(two), q[two], v

    @property
    def base_joints(self) -> tuple[str, ...]:
        """The base's joints in ``model`` (the columns of :meth:`full_state`'s wheel states): wheels, then steering."""
        if self.is_differential or self.base is None:
            return (self.wheels[0].joint, self.wheels[1].joint)
        return self.base.joints


@dataclass(frozen=True)
class _Run:
    """Consecutive driven joints that take consecutive motion columns ``src`` to consecutive q and v indices, with
    one coupling (``multiplier``, ``offset``; 1 and 0 for actuators). Continuous joints (``q_sin`` set) are stored
    as (cos, sin) at q indices ``q`` (cos) and ``q_sin``. Slices, so that filling a state copies without
    temporaries."""

    src: slice
    q: slice
    q_sin: slice | None
    v: slice
    multiplier: float
    offset: float

    def joint_values(self, rows: NDArray[np.float64]) -> NDArray[np.float64]:
        """The joints' positions from motion columns: the leader's times the multiplier plus the offset."""
        x = rows[:, self.src]
        return x if self.multiplier == 1.0 and self.offset == 0.0 else x * self.multiplier + self.offset

    def joint_rates(self, rows: NDArray[np.float64]) -> NDArray[np.float64]:
        x = rows[:, self.src]
        return x if self.multiplier == 1.0 else x * self.multiplier


@dataclass(frozen=True)
class _StateMap:
    """Where the driven joints' motion columns land in one model's (q, v), as runs (:class:`_Run`), in
    :attr:`Robot.driven_joints` order, for :meth:`Robot._configurations`."""

    runs: tuple[_Run, ...]

    @classmethod
    def of(cls, robot: Robot, model: pin.Model) -> _StateMap:
        joints = []  # (src, q, v, multiplier, offset, unbounded) per driven joint
        for name in robot.driven_joints:
            column, mult, off = robot._source(name)
            joint = model.joints[model.getJointId(name)]
            src = 3 + column - len(robot.base_actuators)  # the motion's arm columns follow x_F, y_F, phi
            joints.append((src, joint.idx_q, joint.idx_v, float(mult), float(off), joint.nq == 2))
        groups: list[list[tuple[int, int, int, float, float, bool]]] = []
        for j in joints:
            last = groups[-1][-1] if groups else None
            if (
                last is not None
                and j[3:] == last[3:]
                and (j[0], j[1], j[2]) == (last[0] + 1, last[1] + (2 if j[5] else 1), last[2] + 1)
            ):
                groups[-1].append(j)
            else:
                groups.append([j])
        runs = []
        for g in groups:
            (src, q, v, mult, off, unbounded), k = g[0], len(g)
            step = 2 if unbounded else 1
            sin = slice(q + 1, q + 2 * k, 2) if unbounded else None
            runs.append(_Run(slice(src, src + k), slice(q, q + step * k, step), sin, slice(v, v + k), mult, off))
        return cls(tuple(runs))


def name_hint(name: str, choices: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, list(choices), n=1)
    return f"; did you mean {close[0]!r}?" if close else ""
