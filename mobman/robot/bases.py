"""What a robot stands on: its wheels, their roles, and the base they make (Campion, Bastin and d'Andrea-Novel, 1996).

A ground wheel is a continuous joint with a horizontal axis and a round shape whose lowest point lies on the
ground plane (the lowest of the wheels, :data:`mobman.robot.wheels.GROUND_TOL`). Its role:

- ``fixed``: no rotating joint between it and the root link (its axle is fixed on the platform);
- ``steered``: a vertical revolute or continuous steering joint above it (the nearest rotating joint, with no
  rotating joint above that one) whose axis passes through the wheel's contact point, or beside it only along the
  wheel's axle (PR2's two wheels either side of one rotation joint): the steering angle follows from the motion
  (the axle points at the instantaneous centre of rotation);
- ``caster``: the contact point trails behind the steering axis (an off-centred caster): its swivel angle follows
  an ODE from its initial angle;
- ``swedish``: a fixed wheel of a mecanum base, with the angle gamma between its rollers' axis and its spin axis
  (:class:`constraints.Wheel`).

A steering joint is powered when a ``<transmission>`` names it (in a URDF with no transmissions at all: when it
has an effort limit), else passive; a wheel's spin likewise. A steered wheel or caster whose steering joint is
passive is a support point (locked, as on a differential drive), and the base is made of the others.

The base kinds: ``differential`` (two coaxial fixed wheels and support points, :mod:`mobman.robot.wheels`),
``mecanum`` (three or more Swedish wheels), ``skid_steer`` (four or more fixed wheels on two axles or more, turning
by sliding: not an ideal rolling model), ``steered`` (steered wheels, fixed ones beside them allowed), ``caster``
(powered off-centred casters). Four fixed wheels are a mecanum or a skid-steer base: a URDF cannot say which
(the rollers are rarely modelled), so the kind must be named (``base=``) unless a wheel's joint or link name says
it ("mecanum", "omni", "swedish"; "skid").
"""

from __future__ import annotations

import contextlib
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.errors import RobotError, shown
from mobman.robot.urdf_tree import Joint, UrdfTree, ancestors, link_placements

BASE_KINDS = ("differential", "mecanum", "skid_steer", "steered", "caster")
ROLES = ("fixed", "steered", "caster", "swedish")
REDUNDANCY = ("minimum_norm", "minimum_peak")
"""How redundant base motors share the effort (:mod:`mobman.dynamics.redundancy`): Eq. (14)'s pseudo-inverse, or
the least peak utilisation."""
VERTICAL_TOL = 1e-2  # [-] a steering axis has |z| above 1 - this in the root frame
ON_AXIS_TOL = 1e-3  # [m] a contact this close to the steering axis (along the rolling direction) is on it
SNAP_TOL = 1e-12
"""[m] a steered wheel whose contact lies farther than this (and within :data:`ON_AXIS_TOL`) off its steering axis
is moved onto it (:attr:`Base.moved`): the steered kinematics assume it there, and 72 um (MPO-700's rpy 3.14 for pi)
left its wheels slipping by 1e-4 m/s and Eq. (14) unbalanced."""
DEFAULT_ROLLER_DEG = 45.0
"""|gamma| [deg] of a mecanum wheel's rollers unless given: the usual X arrangement (module docstring of
:func:`default_roller_angle` for the sign)."""
MIN_ROLLER_DEG = 5.0
"""Smallest |gamma| [deg] (from 0 or 180) of a Swedish wheel's rollers: nearer its spin axis, the wheel's rate
grows as cot(gamma) (more than 11 times the sideways speed / r), a wheel no base is built with."""
MECANUM_WORDS = ("mecanum", "omni", "swedish")
SKID_WORDS = ("skid",)


@dataclass(frozen=True)
class BaseWheel:
    """One ground wheel of a base.

    Attributes:
        joint: the wheel's spin joint.
        role: one of :data:`ROLES`.
        radius: r [m].
        centre: the wheel centre in the root link's frame with every joint at 0 [m].
        axis: its unit spin axis there (horizontal).
        roller_angle: gamma [rad] of a Swedish wheel, else None.
        steering: the steering joint (steered wheels and casters), else None.
        steering_powered: the steering joint has a motor.
        powered: the spin has a motor.
        trail: how far the contact point trails behind the steering axis, along the rolling direction [m].
        beside: how far it lies beside the steering axis, along the axle [m].
        pivot: where the steering axis meets the ground plane, (x, y) in the root link's frame [m].
        steering_sign: +1 when the steering axis points up, -1 down (a positive angle turns the wheel by
            steering_sign times it about +z).
    """

    joint: str
    role: str
    radius: float
    centre: tuple[float, float, float]
    axis: tuple[float, float, float]
    roller_angle: float | None = None
    steering: str | None = None
    steering_powered: bool = False
    powered: bool = True

    trail: float = 0.0
    beside: float = 0.0
    pivot: tuple[float, float] = (0.0, 0.0)
    steering_sign: float = 1.0

    def describe(self) -> str:
        """One line for ``mobman info``: the wheel, its role, its steering joint, powered or passive."""
        spin = "powered" if self.powered else "passive"
        if self.role == "swedish":
            what = f"Swedish (mecanum), rollers at {math.degrees(self.roller_angle or 0.0):+.1f} deg to the axle"
        elif self.role == "fixed":
            what = "fixed standard wheel"
        elif self.role == "steered":
            pair = abs(self.beside) > ON_AXIS_TOL
            where = f", {self.beside:+.4f} m beside its axis along the axle" if pair else ""
            kind = "caster wheel (a steered standard wheel of a pair)" if pair else "steered standard wheel"
            power = "powered" if self.steering_powered else "passive"
            what = f"{kind}, steering joint {self.steering!r} ({power}){where}"
        else:
            what = (f"off-centred caster, swivel {self.steering!r} ({'powered' if self.steering_powered else 'passive'}"
                    f"), trail {self.trail:.4f} m")  # fmt: skip
        c = self.centre
        return f"{self.joint!r}: {what}; spin {spin}; radius {self.radius:.4f} m; at ({c[0]:.4f}, {c[1]:.4f}) m"


@dataclass(frozen=True)
class Base:
    """A robot's base: its kind, its wheels (with their roles) and Campion's degrees at q = 0.

    Attributes:
        kind: one of :data:`BASE_KINDS`.
        wheels: the ground wheels taking part (support points excluded), in URDF order.
        mobility: delta_m, the platform freedoms the wheels allow (:mod:`constraints.mobility`).
        steerability: delta_s, the steering directions of the steered wheels.
        rule: how the kind was chosen ("given (base=...)", "from the wheel names", "from the geometry").
        supports: passive steered wheels and casters left as support points (locked).
        freedoms: the base's free motions (platform, wheel spins and steering, every rate free): the velocities
            of the root and the base's joints less the rank of the wheels' rows; motors beyond them are
            redundant (:attr:`redundancy`).
        moved: (wheel joint, its new origin xyz in its parent link [m], the trail removed [m]) for each steered
            wheel whose contact lay within :data:`ON_AXIS_TOL` of its steering axis but not on it (a rounded angle
            such as rpy 3.14 for pi): the model puts it on the axis, which the steered kinematics assume.
    """

    kind: str
    wheels: tuple[BaseWheel, ...]
    mobility: int = 2
    steerability: int = 0
    rule: str = "from the geometry"
    supports: tuple[str, ...] = ()
    freedoms: int = 2
    moved: tuple[tuple[str, tuple[float, float, float], float], ...] = ()

    @property
    def wheel_joints(self) -> tuple[str, ...]:
        return tuple(w.joint for w in self.wheels)

    @property
    def steering_joints(self) -> tuple[str, ...]:
        """Every steering joint of the base's wheels, once each (PR2's carries two wheels), in wheel order."""
        return tuple(dict.fromkeys(w.steering for w in self.wheels if w.steering is not None))

    @property
    def joints(self) -> tuple[str, ...]:
        """The base's moving joints in the full model: wheel spins, then steering joints."""
        return (*self.wheel_joints, *self.steering_joints)

    @property
    def actuated(self) -> tuple[str, ...]:
        """The base's motors: powered wheel spins, then powered steering joints (the actuators' first columns)."""
        steer = dict.fromkeys(w.steering for w in self.wheels if w.steering is not None and w.steering_powered)
        return (*(w.joint for w in self.wheels if w.powered), *steer)

    @property
    def redundancy(self) -> int:
        """How many base motors more than the base's free motions: the dimension of the internal torques."""
        return max(len(self.actuated) - self.freedoms, 0)

    @property
    def differential(self) -> bool:
        return self.kind == "differential"

    @property
    def holonomic(self) -> bool:
        """Can the platform move sideways as well as turn (delta_m + delta_s = 3)?"""
        return self.mobility + self.steerability == 3

    def describe(self) -> list[str]:
        """Lines for ``mobman info``: the kind, Campion's degrees, each wheel and its role."""
        redundancy = self.redundancy if self.kind != "skid_steer" else 0
        lines = [
            f"base: {self.kind} ({self.rule}); Campion's (delta_m, delta_s) = ({self.mobility}, {self.steerability}); "
            f"{len(self.actuated)} base motors for {self.freedoms} free motions at q = 0 (platform, wheel spins and "
            "steering)"
            + (
                f" ({redundancy} redundant: minimum-norm torques, {redundancy}-dimensional internal torques free)"
                if redundancy > 0
                else ""
            )
        ]
        lines += [f"  wheel {w.describe()}" for w in self.wheels]
        if self.supports:
            lines.append(f"  support points (passive steering: locked): {', '.join(self.supports)}")
        if self.kind == "skid_steer":
            lines.append("  skid-steer: the wheels slide sideways to turn; no ideal rolling model holds for it")
        return lines


def differential_base(left: str, right: str, radius: float, track: float, axle_x: float) -> Base:
    """A differential drive's base description: two fixed wheels at (axle_x, +-track / 2) [m]."""
    wheels = tuple(
        BaseWheel(name, "fixed", radius, (axle_x, side * track / 2, radius), (0.0, 1.0, 0.0))
        for name, side in ((left, 1.0), (right, -1.0))
    )
    return Base("differential", wheels, 2, 0, "two coaxial driven wheels", freedoms=2)


def default_roller_angle(x: float, y: float) -> float:
    """gamma [rad] of a mecanum wheel at (x, y) from the wheels' centre [m]: +45 deg where x y > 0, else -45 deg.

    The usual X arrangement (Lynch and Park, Modern Robotics, Sec. 13.2): with the wheel rate positive
    rolling forward, the rates are r w = v_x -+ v_y -+ (l + w) omega, front-left v_x - v_y - (l + w) omega,
    front-right v_x + v_y + (l + w) omega, rear-right v_x - v_y + (l + w) omega, rear-left v_x + v_y - (l + w) omega.
    """
    return math.radians(DEFAULT_ROLLER_DEG if x * y > 0 else -DEFAULT_ROLLER_DEG)


@dataclass(frozen=True)
class _Found:
    joint: Joint
    centre: NDArray[np.float64]
    axis: NDArray[np.float64]
    radius: float
    tread: float
    steering: Joint | None
    steering_axis_point: NDArray[np.float64] | None
    steering_up: float = 1.0

    @property
    def lowest(self) -> float:
        return float(self.centre[2] - self.radius)

    @property
    def contact(self) -> NDArray[np.float64]:
        return self.centre + self.axis * self.tread - np.array([0.0, 0.0, self.radius])


def efforts(text: str) -> dict[str, float]:
    """Each joint's URDF ``<limit effort>`` [N m or N] (0 where it gives none)."""
    import xml.etree.ElementTree as ET

    out = {}
    for element in ET.fromstring(text).iter("joint"):
        limit = element.find("limit")
        try:
            value = float(limit.get("effort", "0")) if limit is not None else 0.0
        except ValueError:
            value = 0.0
        if element.get("name") is not None:
            out[str(element.get("name"))] = value
    return out


def _powered(tree: UrdfTree, model: Mapping[str, float], name: str) -> bool:
    """A motor drives joint ``name``: a ``<transmission>`` names it (in a URDF with none: an effort limit)."""
    if tree.transmitted:
        return name in tree.transmitted
    effort = model.get(name, 0.0)
    return math.isfinite(effort) and effort > 0


def _suspension(
    tree: UrdfTree,
    model: Mapping[str, float],
    placements: Mapping[str, NDArray[np.float64]],
    joint: Joint,
    passive: Sequence[str],
) -> bool:
    """A joint between the root link and a wheel that only carries it: prismatic (TIAGo's springs), or revolute
    about an axis that is not vertical (so it cannot steer) and driven by no motor or named passive (Ridgeback's
    roll rocker). Locked like a passive joint (``Robot.suspension``); the wheel below it is a ground wheel."""
    if joint.type == "prismatic":
        return True
    up = placements[joint.child][:3, :3] @ joint.axis
    unpowered = joint.name in passive or not _powered(tree, model, joint.name)
    return joint.type == "revolute" and abs(abs(up[2]) - 1.0) > VERTICAL_TOL and unpowered


def _found_wheels(
    tree: UrdfTree,
    model: Mapping[str, float],
    source: str,
    package_dirs: Sequence[str],
    base: Path | None,
    passive: Sequence[str] = (),
) -> tuple[list[_Found], list[tuple[str, str, float]]]:
    """Every continuous joint with a round shape and a horizontal axis, fixed or below one vertical steering joint
    (suspension joints aside), and (joint, the joint it hangs from, its lowest point [m]) for each other one."""
    from mobman.robot.wheels import HORIZONTAL_TOL, wheel_shape

    placements = link_placements(tree)
    out, hanging = [], []
    for joint in tree.joints:
        if joint.type != "continuous":
            continue
        placement = placements[joint.child]
        axis = placement[:3, :3] @ joint.axis
        if abs(axis[2]) > HORIZONTAL_TOL:
            continue
        above = [j for j in ancestors(tree, joint.name) if j.type in ("revolute", "continuous", "prismatic")
                 and not _suspension(tree, model, placements, j, passive)]  # fmt: skip
        steering = None
        if above:
            first = above[0]
            up = placements[first.child][:3, :3] @ first.axis
            if abs(abs(up[2]) - 1.0) > VERTICAL_TOL or len(above) > 1:
                with contextlib.suppress(RobotError):  # on an arm or a tilted joint: not a ground wheel found here
                    shape = wheel_shape(tree, joint, placement[:3, :3], package_dirs, base, source)
                    if shape is not None:
                        hanging.append((joint.name, first.name, float(placement[2, 3] - shape.radius)))
                continue
            steering = first
        try:
            shape = wheel_shape(tree, joint, placement[:3, :3], package_dirs, base, source)
        except RobotError:
            continue
        if shape is None:
            _refuse_zero_size(tree, joint.name, joint.child, source)
            continue
        point = placements[steering.child][:3, 3] if steering is not None else None
        sign = 1.0 if steering is None else float(np.sign((placements[steering.child][:3, :3] @ steering.axis)[2]))
        out.append(_Found(joint, placement[:3, 3], axis / np.linalg.norm(axis), shape.radius, shape.tread, steering,
                          point, sign))  # fmt: skip
    return out, hanging


def _refuse_zero_size(tree: UrdfTree, joint: str, link: str, source: str) -> None:
    """A wheel-like joint (continuous, horizontal axis, on the base) whose collision shape has no size is a broken
    wheel, not a support to leave out: the base would run on the others with exit 0."""
    for geom in tree.link(link).collisions:
        empty = (geom.kind in ("cylinder", "sphere") and geom.radius == 0.0) or (
            geom.kind == "box" and geom.size is not None and min(geom.size) == 0.0
        )
        if empty:
            raise RobotError(
                f"{source}: joint {joint!r} turns about a horizontal axis like a wheel, but its link {link!r} has a "
                f"collision {geom.kind} of size 0: give the wheel its shape"
            )


def _named(found: Sequence[_Found], words: Sequence[str]) -> bool:
    pattern = re.compile("|".join(words), re.IGNORECASE)
    return any(pattern.search(f.joint.name) or pattern.search(f.joint.child) for f in found)


def find_base(
    tree: UrdfTree,
    model: Mapping[str, float],
    source: str,
    kind: str | None,
    package_dirs: Sequence[str] = (),
    folder: Path | None = None,
    roller_angles: Mapping[str, float] | None = None,
    named: Sequence[str] | None = None,
    passive: Sequence[str] = (),
) -> Base | None:
    """The base of a URDF that is not a differential drive, or None when it is one (then :mod:`mobman.robot.wheels`).

    ``model``: the URDF's effort limits per joint (:func:`efforts`). ``kind``: the base named by the user (one of
    :data:`BASE_KINDS`) or None; ``roller_angles``: gamma per mecanum wheel joint [deg]; ``named``: the
    differential drive's wheels when the user named them; ``passive``: the joints named passive (a revolute one
    above a wheel is a suspension). A base that cannot be told apart, or that the kind
    given does not fit, is a one-line
    :class:`RobotError`; none suggests a model that would be wrong.
    """
    from mobman.robot.wheels import GROUND_TOL

    if kind is not None and kind not in BASE_KINDS:
        raise RobotError(f"base must be one of {', '.join(BASE_KINDS)}, got {kind!r}")
    found, hanging = _found_wheels(tree, model, source, package_dirs, folder, passive)
    if not found:
        return None  # the differential wheel rule says what is missing
    low = min(f.lowest for f in found)
    touching = [(name, joint) for name, joint, lowest in hanging if lowest <= low + GROUND_TOL]
    if touching:
        listed = ", ".join(f"{name} (below {joint})" for name, joint in touching)
        raise RobotError(
            f"{source}: wheels on the ground hang from powered joints that cannot steer them (not vertical): "
            f"{listed}; mobman would take them for arm joints turning in the air. A joint that only carries a wheel "
            "(a suspension) is locked when it is named passive (passive = [...], --passive)"
        )
    ground = [f for f in found if f.lowest <= low + GROUND_TOL]
    # On a base named mecanum or skid-steer, a steering joint named passive is locked at 0: its wheel is fixed
    # (youBot's description puts each mecanum wheel below a powered caster joint, for Gazebo)
    locked = set(passive) if kind in ("mecanum", "skid_steer") else set()
    fixed = [f for f in ground if f.steering is None or f.steering.name in locked]
    steered = [f for f in ground
               if f.steering is not None and f not in fixed and _powered(tree, model, f.steering.name)]
    supports = tuple(f.joint.name for f in ground if f.steering is not None and f not in steered and f not in fixed)
    if roller_angles and kind not in (None, "mecanum"):
        raise RobotError(f"{source}: roller_angles apply to a mecanum base, not to a {kind} one")
    if kind in (None, "differential") and named is not None and not steered:
        others = [f.joint.name for f in fixed if f.joint.name not in named]
        if others:
            raise RobotError(
                f"{source}: {len(fixed)} fixed wheels touch the ground ({', '.join(f.joint.name for f in fixed)}): "
                f"naming two of them as a differential drive would leave {', '.join(others)} as frictionless support "
                'points, a wrong model; name the base with base = "mecanum" or base = "skid_steer" '
                "(--base mecanum | skid_steer)"
            )
    if kind == "differential" and steered:
        raise RobotError(
            f"{source}: base = 'differential', but wheels below powered steering joints touch the ground "
            f"({', '.join(f.joint.name for f in steered)}): a steered base, which a differential drive would model "
            'wrongly (its steering joints as an arm); leave base out or name it base = "steered"'
        )
    if kind == "differential" or (kind is None and not steered and len(fixed) <= 2):
        return None
    if kind in ("steered", "caster") and not steered:
        raise RobotError(
            f"{source}: base = {kind!r} needs a wheel below a powered vertical steering joint, and there is none "
            f"(wheels on the ground: {', '.join(f.joint.name for f in ground)})"
        )
    if kind in ("mecanum", "skid_steer") and (steered or len(fixed) < 3):
        lock = (f"; name their steering joints passive to lock them at 0 and make those wheels fixed (passive = "
                f"[{', '.join(repr(f.steering.name) for f in steered if f.steering is not None)}])" if steered else "")
        raise RobotError(
            f"{source}: base = {kind!r} needs three or more fixed wheels on the ground and no steered ones; found "
            f"{len(fixed)} fixed ({', '.join(f.joint.name for f in fixed) or 'none'}) and {len(steered)} steered{lock}"
        )
    if roller_angles and steered:
        raise RobotError(f"{source}: roller_angles apply to a mecanum base, not to one with steered wheels")
    if steered:
        wheels = [_steered_wheel(f, tree, model) if f.steering is not None else _fixed_wheel(f, tree, model)
                  for f in ground if f.steering is None or f in steered]  # fmt: skip
        auto = "caster" if any(w.role == "caster" or abs(w.beside) > ON_AXIS_TOL for w in wheels) else "steered"
        _check_steered_kind(kind, auto, wheels, source)
        moved = tuple(_onto_axis(tree, w) for w in wheels if w.role == "steered" and abs(w.trail) > SNAP_TOL)
        return Base(kind or auto, tuple(wheels), rule=_rule(kind, "from the geometry"), supports=supports,
                    moved=moved)  # fmt: skip
    names = ", ".join(f.joint.name for f in fixed)
    if kind is None:
        if _named(fixed, MECANUM_WORDS):
            kind, rule = "mecanum", "from the wheel names"
        elif _named(fixed, SKID_WORDS):
            kind, rule = "skid_steer", "from the wheel names"
        else:
            raise RobotError(
                f"{source}: {len(fixed)} fixed wheels touch the ground ({names}): a mecanum or a skid-steer base, "
                f'which a URDF cannot tell apart{_mesh_hint(tree, fixed)}; name it with base = "mecanum" or '
                'base = "skid_steer" (--base mecanum | skid_steer)'
            )
    else:
        rule = _rule(kind, "")
    if roller_angles and kind != "mecanum":
        raise RobotError(f"{source}: roller_angles apply to a mecanum base, not to a {kind} one")
    base_wheels = [_fixed_wheel(f, tree, model) for f in fixed]
    if kind == "mecanum":
        base_wheels = _rollers(base_wheels, roller_angles or {}, source)
    return Base(kind, tuple(base_wheels), rule=rule, supports=supports)


def _check_steered_kind(kind: str | None, auto: str, wheels: Sequence[BaseWheel], source: str) -> None:
    """A one-line :class:`RobotError` where the base named does not fit its steered wheels: ``caster`` where every
    contact lies on its steering axis (a car-like base), ``steered`` where wheels trail behind theirs."""
    on_axis = [w.joint for w in wheels if w.role == "steered" and abs(w.beside) <= ON_AXIS_TOL]
    if kind == "caster" and auto == "steered":
        raise RobotError(
            f"{source}: base = 'caster', but every steered wheel touches the ground on its steering axis "
            f"({', '.join(on_axis)}): steered standard wheels, not casters; leave base out or name it base = 'steered'"
        )
    trailing = [f"{w.joint} ({w.trail:+.4f} m)" for w in wheels if w.role == "caster"]
    if kind == "steered" and trailing:
        raise RobotError(
            f"{source}: base = 'steered', but wheels trail behind their steering axes ({', '.join(trailing)}): "
            "off-centred casters, whose swivel angles follow the motion's history; name it base = 'caster'"
        )


def _mesh_hint(tree: UrdfTree, found: Sequence[_Found]) -> str:
    """A clue the wheels' mesh file names give (TIAGo Pro's lie under omni_base/), said as a clue only."""
    pattern = re.compile("|".join(MECANUM_WORDS), re.IGNORECASE)
    for f in found:
        link = tree.link(f.joint.child)
        for g in (*link.visuals, *link.collisions):
            if g.filename and pattern.search(g.filename):
                tail = "/".join(g.filename.rsplit("/", 3)[-3:])
                return f" (the mesh of {link.name!r}, .../{tail}, suggests omni wheels; no roller is modelled)"
    return ""


def _rule(kind: str | None, otherwise: str) -> str:
    return f"given (base = {kind!r})" if kind is not None else otherwise


def _fixed_wheel(f: _Found, tree: UrdfTree, model: Mapping[str, float]) -> BaseWheel:
    return BaseWheel(f.joint.name, "fixed", f.radius, tuple(f.centre), tuple(f.axis),  # type: ignore[arg-type]
                     powered=_powered(tree, model, f.joint.name))  # fmt: skip


def _steered_wheel(f: _Found, tree: UrdfTree, model: Mapping[str, float]) -> BaseWheel:
    assert f.steering is not None and f.steering_axis_point is not None
    offset = (f.contact - f.steering_axis_point)[:2]
    rolling = np.array([-f.axis[1], f.axis[0]])  # z x axis, horizontal
    trail = float(offset @ rolling)
    beside = float(offset @ f.axis[:2])
    role = "caster" if abs(trail) > ON_AXIS_TOL else "steered"
    return BaseWheel(f.joint.name, role, f.radius, tuple(f.centre), tuple(f.axis),  # type: ignore[arg-type]
                     steering=f.steering.name, steering_powered=True, powered=_powered(tree, model, f.joint.name),
                     trail=trail, beside=beside, pivot=(float(f.steering_axis_point[0]),
                     float(f.steering_axis_point[1])), steering_sign=f.steering_up)  # fmt: skip


def _onto_axis(tree: UrdfTree, wheel: BaseWheel) -> tuple[str, tuple[float, float, float], float]:
    """(joint, origin xyz in its parent link [m], trail [m]) that puts a steered wheel's contact on its steering
    axis: the joint origin moved by -trail along the rolling direction (horizontal, in the root frame)."""
    joint = tree.joint(wheel.joint)
    assert joint is not None
    rolling = np.array([-wheel.axis[1], wheel.axis[0], 0.0])
    rolling /= np.linalg.norm(rolling)
    parent = link_placements(tree)[joint.parent][:3, :3]
    xyz = joint.origin[:3, 3] - parent.T @ (wheel.trail * rolling)
    return wheel.joint, (float(xyz[0]), float(xyz[1]), float(xyz[2])), wheel.trail


def _cot(degrees: float) -> str:
    tan = math.tan(math.radians(degrees))
    return f"{abs(1.0 / tan):.4g}" if tan != 0.0 else "infinity"


def _rollers(wheels: list[BaseWheel], given: Mapping[str, float], source: str) -> list[BaseWheel]:
    """Mecanum wheels with their roller angles: ``given`` [deg] per joint, else :func:`default_roller_angle`."""
    unknown = [name for name in given if name not in {w.joint for w in wheels}]
    if unknown:
        raise RobotError(f"{source}: roller_angles names {unknown[0]!r}, which is not one of the base's wheels "
                         f"({', '.join(w.joint for w in wheels)})")  # fmt: skip
    cx = float(np.mean([w.centre[0] for w in wheels]))
    cy = float(np.mean([w.centre[1] for w in wheels]))
    out = []
    for w in wheels:
        if w.joint in given:
            value = given[w.joint]
            if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)):
                raise RobotError(f"{source}: roller angle of {w.joint!r} must be a number of degrees, got "
                                 f"{shown(value)}")  # fmt: skip
            if abs(math.sin(math.radians(value))) < math.sin(math.radians(MIN_ROLLER_DEG)):
                raise RobotError(
                    f"{source}: roller angle of {w.joint!r} is {value!r} deg, within {MIN_ROLLER_DEG:g} deg of its "
                    "spin axis: such rollers barely roll (the wheel would spin cot(gamma) = "
                    f"{_cot(value)} times the platform's speed along its axle, divided by r); mecanum wheels have "
                    "45 deg, omni wheels 90"
                )
            gamma = math.radians(float(value))
        else:
            x, y = w.centre[0] - cx, w.centre[1] - cy
            if abs(x) < 1e-9 or abs(y) < 1e-9:
                raise RobotError(f"{source}: wheel {w.joint!r} lies on the base's centre line: its roller angle has no "
                                 f"default; give it with roller_angles")  # fmt: skip
            gamma = default_roller_angle(x, y)
        out.append(BaseWheel(w.joint, "swedish", w.radius, w.centre, w.axis, gamma, powered=w.powered))
    return out


def with_mobility(base: Base, model: pin.Model, root_v: Sequence[int], source: str) -> Base:
    """``base`` with Campion's (delta_m, delta_s) at the neutral configuration; an over-constrained one refused."""
    from dataclasses import replace

    from constraints import ModelError, RollingWheelConstraint, Wheel, base_mobility, require_mobility

    if base.kind == "skid_steer":  # turning by sliding: the ideal rows leave it delta_m = 1 (straight only)
        wheels = [Wheel(w.joint, w.radius) for w in base.wheels]
    else:
        wheels = [Wheel(w.joint, w.radius, w.roller_angle) for w in base.wheels]
    constraint = RollingWheelConstraint(model, wheels)
    q = pin.neutral(model)
    steered = [i for i, w in enumerate(base.wheels) if w.role == "steered"]
    mob = base_mobility(constraint, q, root_v, steered)
    from constraints import matrix_rank

    columns = [*root_v, *(model.joints[model.getJointId(n)].idx_v for n in base.joints)]
    freedoms = len(columns) - matrix_rank(constraint.matrix(q)[:, columns])
    if base.kind != "skid_steer":
        fixed = [w for w, b in zip(wheels, base.wheels) if b.steering is None]
        check = mob
        if mob.mobility == 0 and len(fixed) < len(wheels):
            # steered wheels at their URDF angle 0 need not agree on a centre of rotation (MPO-700's right wheels
            # turned by rpy 3.14, not pi): they steer. Only the fixed wheels can over-constrain the base.
            check = base_mobility(RollingWheelConstraint(model, fixed), q, root_v) if fixed else mob.__class__(3, 0)
        try:
            require_mobility(check, [b.joint for b in base.wheels if b.steering is None] or base.wheel_joints)
        except ModelError as exc:
            raise RobotError(f"{source}: {exc}") from exc
    return replace(base, mobility=mob.mobility, steerability=mob.steerability, freedoms=freedoms)


def require_differential(robot: object, what: str) -> None:
    """A one-line :class:`RobotError` when ``robot`` does not stand on a differential drive: ``what`` (a command or
    an analysis) models only that base, and would give a wrong answer on another."""
    kind = getattr(robot, "base_kind", "differential")
    if kind != "differential":
        raise RobotError(f"{what} does not support {kind} bases yet")
