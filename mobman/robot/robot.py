"""Load a robot: a URDF into Pinocchio with a planar root joint.

The root joint is a composite of a prismatic joint along world x, one along
world y and a revolute joint about z, so that its three coordinates and
velocities are the world-frame (x_F, y_F, phi) of the reference point F and
their time derivatives (nq = nv = 3). F lies on the heading, l_G
(``Robot.reference_offset``, Eq. (1)) ahead of the wheel axle's midpoint. By
default F is the root link's origin (the paper's robot: the arm mount point,
l_G = 0.5 m; TIAGo: on the axle, l_G = 0). With ``reference_offset=d`` the
URDF gets a new root link ``mobman_reference_point`` at F, d ahead of the
axle, from which the old root link hangs by a fixed joint: Pinocchio merges
them into one body, so q[0:3] is exactly F's pose and every consumer of the
URDF text (the viewer's geometry) sees the same frames.

Two models are built:

- ``model``: every joint of the URDF except the locked ones, the wheels
  included (continuous joints: nq = 2 as (cos, sin), nv = 1). This is
  formulation (b), whose no-slip constraints come from the wheel geometry.
- ``reduced_model``: the wheels locked too, so that q = [x_F, y_F, phi,
  theta_1, ..., theta_n] exactly, the paper's coordinates (formulation (a)).
  With massless wheels the two models have the same dynamics.

Locked in both: passive joints named by the user (at 0, or the nearest URDF
position limit when 0 lies outside them) and the continuous joints that are
not driven wheels (casters, at angle 0).
"""

from __future__ import annotations

import contextlib
import math
import numbers
import os
import stat
import sys
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from constraints import Wheel
from mobman.errors import MobmanWarning, RobotError, shown
from mobman.robot.bases import Base, differential_base, efforts, find_base, with_mobility
from mobman.robot.paper_description import paper_urdf
from mobman.robot.paper_parameters import PAPER, PaperParameters
from mobman.robot.pinocchio_model import (
    ANGULAR as ANGULAR,  # re-exported: the Robot API lives in mobman.robot.pinocchio_model
)
from mobman.robot.pinocchio_model import JOINT_KINDS as JOINT_KINDS
from mobman.robot.pinocchio_model import LINEAR as LINEAR
from mobman.robot.pinocchio_model import ROOT_JOINT, V_EPS, Coupling, Robot, name_hint, planar_root_joint
from mobman.robot.pinocchio_model import ROOT_UNITS as ROOT_UNITS
from mobman.robot.pinocchio_model import ActuatorLimits as ActuatorLimits
from mobman.robot.pinocchio_model import GivenLimits as GivenLimits
from mobman.robot.pinocchio_model import Units as Units
from mobman.robot.skid_friction import with_skid
from mobman.robot.urdf_tree import UrdfTree, ancestors, parse_tree, with_joint_origin, with_reference_link
from mobman.robot.wheels import DriveGeometry, find_drive, wheel_names

PAPER_ARM_JOINTS = ("joint_1", "joint_2")
PAPER_WHEEL_JOINTS = ("wheel_left_joint", "wheel_right_joint")
END_EFFECTOR_FRAME = "end_effector"
REFERENCE_LINK = "mobman_reference_point"
REFERENCE_JOINT = "mobman_reference_joint"
OFFSET_TOL = 1e-9  # [m] a reference offset this close to the root link's own needs no new link
DISTANCE_TOL = 1e-9  # [m] end-effector candidates this close in distance are tied


@contextlib.contextmanager
def quiet_c_stderr() -> Iterator[None]:
    """Send file descriptor 2 to /dev/null: urdfdom prints its C++ errors there before Pinocchio raises."""
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no descriptor 2 (a daemon): nothing to silence
        yield
        return
    sink = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(sink, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(sink)


def _build(urdf: str, source: str) -> pin.Model:
    try:
        with quiet_c_stderr():
            return pin.buildModelFromXML(urdf, planar_root_joint(), ROOT_JOINT)
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotError(f"{source} does not load into Pinocchio: {first}") from exc


EXAMPLE_ROBOTS = ("tiago", "tiago_no_hand", "tiago_pro")
"""Robots of example-robot-data that :func:`load_robot` knows by name."""


def _paper_robot(params: PaperParameters, end_effector: str | None) -> Robot:
    robot = robot_from_urdf(
        paper_urdf(params),
        "the paper's tables",
        wheels=PAPER_WHEEL_JOINTS,
        end_effector=end_effector or END_EFFECTOR_FRAME,
    )
    if robot.reduced_model.nq != 3 + len(PAPER_ARM_JOINTS) or robot.arm_joints != PAPER_ARM_JOINTS:
        raise RobotError(f"the paper robot's reduced model has nq={robot.reduced_model.nq}; expected 5")
    wheels = (Wheel(PAPER_WHEEL_JOINTS[0], params.r), Wheel(PAPER_WHEEL_JOINTS[1], params.r))
    rule = "given" if end_effector is not None else "the paper's arm tip, l_2 along link 2"
    return replace(robot, wheels=wheels, track=params.b, reference_offset=params.l_G, params=params,
                   wheel_radius_source="Table 1 (r)", end_effector_rule=rule)  # fmt: skip


def _example_robot_urdf(name: str) -> tuple[str, str]:
    """The URDF text and normalised path of an example-robot-data robot (meshes: package://example-robot-data/...).

    The path comes from the loader's class attributes: instantiating a loader would build the robot, meshes included.
    """
    from example_robot_data import robots_loader

    try:
        loader = robots_loader.ROBOTS[name]
        subpath = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
        path = Path(loader.model_path or robots_loader.getModelPath(subpath), subpath).resolve()
        return path.read_text(encoding="utf-8"), str(path)
    except Exception as exc:  # the loader raises its own error types
        raise RobotError(f"example-robot-data cannot give the URDF of {name!r}: {exc}") from exc


def _read_urdf(source: str | Path) -> tuple[str, str]:
    """The text and normalised path of a URDF file; non-regular files (FIFOs, directories) are refused unopened."""
    known = ", ".join(("paper", *EXAMPLE_ROBOTS))
    raw = str(source)
    if "\x00" in raw:
        raise RobotError(f"robot path {shown(raw)} contains a NUL byte")
    path = Path(source)
    try:
        info = path.stat()
    except OSError as exc:
        raise RobotError(f"cannot read robot {shown(raw)}: {exc.strerror or exc} (known names: {known})") from exc
    if not stat.S_ISREG(info.st_mode):
        raise RobotError(f"robot {shown(raw)} is not a regular file (a URDF file or one of: {known})")
    where = str(path.resolve())
    try:
        return path.read_text(encoding="utf-8"), where
    except OSError as exc:
        raise RobotError(f"cannot read robot {where}: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise RobotError(f"robot {where} is not UTF-8 text (byte {exc.start})") from exc


def load_robot(
    source: str | Path | None = None,
    *,
    wheels: Sequence[str] | None = None,
    params: PaperParameters | None = None,
    reference_offset: float | None = None,
    wheel_radius: float | None = None,
    passive: Sequence[str] = (),
    end_effector: str | None = None,
    couplings: Sequence[Sequence[object]] = (),
    joint_friction: bool = True,
    track: float | None = None,
    contacts: Sequence[str | Sequence[float]] | None = None,
    base: str | None = None,
    roller_angles: Mapping[str, float] | None = None,
    skid: Mapping[str, float] | Sequence[tuple[str, float]] | None = None,
    redundancy: str | None = None,
) -> Robot:
    """Load a wheeled mobile manipulator (a differential drive or another base) with a planar root joint.

    Args:
        source: None or "paper" for the paper's robot (Tables 1 and 2, from
            :func:`mobman.robot.paper_description.paper_urdf`, identical to the committed
            ``urdf/paper_robot.urdf``); a name of :data:`EXAMPLE_ROBOTS`; or a URDF file path.
        wheels: the driven wheels' joint names (left, right), to override the search.
        params: the paper robot's parameters (only for the paper's robot).
        reference_offset: l_G of Eq. (1): F lies this far ahead of the wheel
            axle's midpoint along the heading [m] (negative: behind). Default:
            F is the root link's origin. Not for the paper's robot, whose F
            is its l_G (``params``).
        wheel_radius: the driven wheels' radius [m], instead of reading it from their shapes.
        passive: joints no motor drives: locked at 0 (or the nearest position
            limit) and never actuators. The joints between the root link and a
            driven wheel (a suspension) are passive without being named.
        track: the distance between the wheels' contact points [m], instead of
            measuring it between the treads' centres.
        contacts: the ground contacts besides the driven wheels, instead of
            those found (see :mod:`mobman.contact.geometry`): each a link name
            or an [x, y] point in the root link's frame [m].
        end_effector: the end-effector frame's name. Default (URDF robots):
            the deepest actuated joint (most actuated joints between it and
            the root; where the deepest chains branch, as into a hand's
            fingers, the joint where they branch) carries it; of the links
            fixed to that joint, the one farthest from the joint's origin.
            The paper's robot: ``end_effector``.
        couplings: joints moved by another joint's actuator, which the URDF does not couple with
            ``<mimic>``: (follower, leader, multiplier, offset) each, q_follower = multiplier * q_leader +
            offset [rad or m] (a telescoping arm's stages driven by one motor). A follower has no actuator
            of its own; its leader's effort includes its own (see :class:`mobman.robot.pinocchio_model.Coupling`).
        joint_friction: the URDF's joint ``<dynamics damping friction>`` enter the efforts (default); False
            leaves them out.
        base: the base's kind (:data:`mobman.robot.bases.BASE_KINDS`) where the URDF cannot say it (four fixed
            wheels: "mecanum" or "skid_steer"); default: found (:mod:`mobman.robot.bases`).
        roller_angles: a mecanum wheel's roller angle gamma [deg] per wheel joint (default +-45, the X arrangement).
        skid: a skid-steered base's friction and ICR (``rolling_resistance``, ``lateral_friction``, ``x_icr``:
            :mod:`mobman.robot.skid_friction`, whose defaults apply without it).
        redundancy: how redundant base motors share the effort: "minimum_norm" (default, Eq. (14)'s
            pseudo-inverse) or "minimum_peak" (the least peak utilisation |tau_i| / effort limit,
            :mod:`mobman.dynamics.redundancy`).

    Every other revolute, prismatic or continuous joint is an actuator, except
    the followers of ``<mimic>`` elements and of ``couplings``; continuous
    joints that no actuated joint carries (casters) are locked. Errors are :class:`RobotError`
    with one line naming the file and the problem.
    """
    if source is None or str(source) == "paper":
        for key, value in (("wheels", wheels), ("reference_offset", reference_offset), ("track", track),
                           ("wheel_radius", wheel_radius), ("passive", tuple(passive) or None),
                           ("couplings", tuple(couplings) or None), ("contacts", contacts),
                           ("base", None if base == "differential" else base),
                           ("roller_angles", roller_angles), ("skid", skid), ("redundancy", redundancy)):  # fmt: skip
            if value is not None:
                hint = (
                    " (its F is l_G ahead of the axle: set PaperParameters(l_G=...))"
                    if key == "reference_offset"
                    else ""
                )
                raise RobotError(f"{key} does not apply to the paper's robot{hint}")
        if params is not None and not isinstance(params, PaperParameters):
            raise RobotError(f"params must be PaperParameters, got {type(params).__name__}")
        return _paper_robot(PAPER if params is None else params, end_effector)
    if params is not None:
        raise RobotError(f"params applies to the paper's robot only, not to {str(source)!r}")
    if str(source) in EXAMPLE_ROBOTS:
        text, where = _example_robot_urdf(str(source))
    else:
        text, where = _read_urdf(source)
    # package://pkg/... resolves below one of these: the file's folder and its ancestors.
    folders = tuple(str(p) for p in Path(where).parents[:5])
    robot = robot_from_urdf(text, where, wheels, folders, reference_offset=reference_offset,
                            wheel_radius=wheel_radius, passive=passive, end_effector=end_effector,
                            base=Path(where).parent, track=track, contacts=contacts, couplings=couplings,
                            joint_friction=joint_friction, base_kind=base, roller_angles=roller_angles)  # fmt: skip
    given = {"wheels": wheels, "reference_offset": reference_offset, "wheel_radius": wheel_radius,
             "passive": passive, "end_effector": end_effector, "track": track,
             "contacts": robot.contacts, "couplings": tuple(tuple(c) for c in couplings),
             "joint_friction": None if joint_friction else False, "base": base,
             "roller_angles": None if roller_angles is None else tuple(sorted(dict(roller_angles).items())),
             "skid": None if skid is None else tuple(sorted(dict(skid).items())), "redundancy": redundancy}  # fmt: skip
    options = tuple((k, tuple(v) if isinstance(v, (list, tuple)) else v) for k, v in given.items()
                    if v is not None and (not isinstance(v, (list, tuple)) or v or k == "contacts"))  # fmt: skip
    robot = replace(with_skid(robot, skid), loaded_as=str(source), options=options)
    return robot if redundancy is None else with_redundancy(robot, redundancy)


def with_redundancy(robot: Robot, redundancy: str) -> Robot:
    """``robot`` whose redundant base motors share the effort by ``redundancy`` (``load_robot``'s keyword)."""
    from mobman.robot.bases import REDUNDANCY

    if redundancy not in REDUNDANCY:
        raise RobotError(f"redundancy must be one of {', '.join(REDUNDANCY)}, got {shown(redundancy)}")
    base = robot.base
    if redundancy != "minimum_norm" and base is not None and base.kind == "skid_steer":
        raise RobotError(
            f"redundancy = {redundancy!r} chooses among an ideal base's torques; {robot.name}'s skid-steered wheels "
            "share theirs by the sliding model's rule (docs/bases.md)"
        )
    if redundancy != "minimum_norm" and (base is None or base.redundancy == 0):
        raise RobotError(
            f"redundancy = {redundancy!r} chooses among the torques of redundant base motors, and {robot.name}'s "
            f"{robot.base_kind} base has none (each free motion has its own motor)"
        )
    return replace(robot, redundancy=redundancy)


def _couplings(
    tree: UrdfTree, kinds: dict[str, str], source: str, given: Sequence[Sequence[object]]
) -> tuple[Coupling, ...]:
    """The couplings of the URDF's ``<mimic>`` elements and of ``given``, each resolved to an actuated leader.

    A ``<mimic>`` on a locked joint (passive, caster) is left out: the joint holds still. ``given`` replaces a
    ``<mimic>`` of the same follower.
    """
    raw: dict[str, tuple[str, float, float, str]] = {}
    for joint in tree.joints:
        if joint.mimic is not None and kinds.get(joint.name) in ("revolute", "prismatic", "continuous"):
            raw[joint.name] = (*joint.mimic, "URDF <mimic>")
    if isinstance(given, (str, bytes)):
        raise RobotError(f"couplings must be (follower, leader, multiplier, offset) entries, got {given!r}")
    for entry in given:
        ok = not isinstance(entry, (str, bytes)) and len(entry) == 4
        follower, leader, multiplier, offset = entry if ok else (None, None, None, None)
        numbers_ok = all(isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)
                         for x in (multiplier, offset))  # fmt: skip
        if not (ok and isinstance(follower, str) and isinstance(leader, str) and numbers_ok):
            raise RobotError(f"a coupling must be (follower, leader, multiplier, offset), got {entry!r}")
        for role, name in (("follower", follower), ("leader", leader)):
            if name not in kinds:
                raise RobotError(f"{source}: coupling {role} {name!r} is not a moving joint"
                                 f"{name_hint(name, list(kinds))}")  # fmt: skip
        if kinds[follower] not in ("revolute", "prismatic", "continuous"):
            raise RobotError(f"{source}: joint {follower!r} cannot follow {leader!r}: it is a {kinds[follower]} joint")
        raw[follower] = (leader, float(multiplier), float(offset), "couplings")  # type: ignore[arg-type]
    out = []
    for follower in raw:
        leader, multiplier, offset, origin = raw[follower]
        seen = [follower]
        while leader in raw:  # a follower of a follower: compose the two maps
            if leader in seen:
                raise RobotError(f"{source}: the couplings of {', '.join(seen)} form a loop")
            seen.append(leader)
            up, m2, c2, _ = raw[leader]
            leader, multiplier, offset = up, multiplier * m2, multiplier * c2 + offset
        if leader not in kinds:
            raise RobotError(f"{source}: joint {follower!r} mimics {leader!r}, which is not a moving joint")
        if kinds[leader] not in ("revolute", "prismatic", "continuous"):
            raise RobotError(
                f"{source}: joint {follower!r} follows {leader!r}, a {kinds[leader]} joint: only an arm actuator can "
                f"lead (name {follower!r} passive to lock it)"
            )
        if multiplier == 0:
            raise RobotError(
                f"{source}: joint {follower!r} follows {leader!r} with multiplier 0, so it would never move "
                f"(name {follower!r} passive to lock it)"
            )
        out.append(Coupling(follower, leader, multiplier, offset, origin))
    return tuple(out)


def _lock(model: pin.Model, tree: UrdfTree, names: Sequence[str]) -> pin.Model:
    """``model`` with ``names`` locked: revolute/prismatic at 0 clipped into the URDF limits, continuous at angle 0."""
    if not names:
        return model
    q = pin.neutral(model)
    for name in names:
        joint = tree.joint(name)
        jid = model.getJointId(name)
        if joint is not None and joint.type in ("revolute", "prismatic"):
            lower = -math.inf if joint.lower is None else joint.lower
            upper = math.inf if joint.upper is None else joint.upper
            q[model.joints[jid].idx_q] = min(max(0.0, lower), upper)
    return pin.buildReducedModel(model, [model.getJointId(n) for n in names], q)


def _end_effector(model: pin.Model, root_link: str) -> tuple[str, str]:
    """The default end effector of a reduced model (see :func:`load_robot`) and the sentence saying why."""
    depth = [0] * model.njoints
    for jid in range(2, model.njoints):
        depth[jid] = depth[model.parents[jid]] + 1
    deepest = max(depth)
    if deepest == 0:
        return root_link, "the root link: the robot has no actuated joints besides its wheels"
    tips = [jid for jid in range(model.njoints) if depth[jid] == deepest]

    def chain(jid: int) -> list[int]:
        out = [jid]
        while jid > 0:
            jid = model.parents[jid]
            out.append(jid)
        return out

    common = set(chain(tips[0])).intersection(*(chain(t) for t in tips[1:]))
    joint = max(common, key=lambda j: depth[j])
    candidates = [f for f in model.frames if f.parentJoint == joint and f.type == pin.FrameType.BODY]
    best = max(np.linalg.norm(f.placement.translation) for f in candidates)
    name = [f.name for f in candidates if np.linalg.norm(f.placement.translation) >= best - DISTANCE_TOL][-1]
    where = f"{model.names[joint]!r}"
    parts = {chain(t)[chain(t).index(joint) - 1] for t in tips if t != joint}  # the first joint of each branch
    arms = [j for j in parts if sum(model.inertias[k].mass for k in model.subtrees[j]) >= ARM_MASS]
    if len(arms) > 1:  # arms, not a hand's fingers, part there: no one of them is the end effector
        return name, (f"{GUESS}: the link farthest ({best:.4f} m) from {where}, where {len(arms)} arms (chains of "
                      f"actuated joints carrying {ARM_MASS:g} kg or more each) part; name another with end_effector= "
                      "(a [payload] without a link is carried there)")  # fmt: skip
    if len(tips) > 1:
        where += f", where the {len(tips)} deepest chains of actuated joints branch"
    else:
        where += f", the end of the longest chain of actuated joints ({deepest})"
    return name, f"the link farthest ({best:.4f} m) from {where}; name another with end_effector="


ARM_MASS = 1.0
"""[kg] A branch of the deepest chains that carries this much is an arm (TIAGo Pro's 6.6 kg, TIAGo++'s 10 kg), not a
finger (TIAGo's 0.08 kg, HSR's 0.11 kg)."""
GUESS = "a guess"
"""Said in an end-effector rule that is a guess: the robot's notes (its warnings) repeat that rule."""


def _end_effector_notes(source: str, end_effector: str, rule: str) -> tuple[str, ...]:
    """A warning where the default end effector is a guess (several arms branch at its joint: TIAGo++'s torso)."""
    return (f"{source}: end effector {end_effector!r} is {rule}",) if rule.startswith(f"{GUESS}:") else ()


def _base_role(general: Base | None, name: str, names: Sequence[str]) -> str:
    """What joint ``name`` is to the base, for the refusal to make it passive: fixed, a driven wheel, or a powered
    steering joint (its transmission or effort limit says a motor turns it: youBot's caster joints)."""
    if name not in names:
        return "fixed"
    steered = [] if general is None else [w.joint for w in general.wheels if w.steering == name]
    if not steered:
        return "a driven wheel"
    return (f"the powered steering joint of {', '.join(steered)} (a transmission or an effort limit says a motor "
            "turns it); a steering joint that is not there (a mecanum wheel modelled below one, as youBot's) is locked "
            'with the base named: base = "mecanum" (--base mecanum) and passive = [its steering joints]')


def _actuated_ancestor(tree: UrdfTree, name: str, passive: Sequence[str]) -> str | None:
    """The nearest revolute or prismatic joint (not passive) between joint ``name`` and the root, or None."""
    by_child = {j.child: j for j in tree.joints}
    joint = tree.joint(name)
    while joint is not None and joint.parent in by_child:
        joint = by_child[joint.parent]
        if joint.type in ("revolute", "prismatic") and joint.name not in passive:
            return joint.name
    return None


def robot_from_urdf(
    text: str,
    source: str = "URDF",
    wheels: Sequence[str] | None = None,
    package_dirs: tuple[str, ...] = (),
    *,
    reference_offset: float | None = None,
    wheel_radius: float | None = None,
    passive: Sequence[str] = (),
    end_effector: str | None = None,
    base: Path | None = None,
    couplings: Sequence[Sequence[object]] = (),
    joint_friction: bool = True,
    track: float | None = None,
    contacts: Sequence[str | Sequence[float]] | None = None,
    base_kind: str | None = None,
    roller_angles: Mapping[str, float] | None = None,
) -> Robot:
    """A :class:`Robot` from URDF text (see :func:`load_robot`; ``base``: the folder relative mesh paths start from)."""
    if not isinstance(joint_friction, bool):
        raise RobotError(f"joint_friction must be true or false, got {joint_friction!r}")
    for key, value in (("wheels", wheels), ("passive", passive)):
        if isinstance(value, str) or not (value is None or all(isinstance(v, str) for v in value)):
            raise RobotError(f"{key} must be a sequence of joint names, got {value!r}")
    declared = None if contacts is None else _declared_contacts(contacts)
    if roller_angles is not None:
        roller_angles = dict(roller_angles)  # a mapping or (joint, angle) pairs (a scenario's, hashable)
    tree = parse_tree(text, source)
    general = find_base(tree, efforts(text), source, base_kind, package_dirs, base, roller_angles, wheels, passive)
    moved = () if general is None else general.moved
    if moved:  # steered wheels put exactly on their steering axes, as the steered kinematics assume
        for joint_name, xyz, _ in moved:
            text = with_joint_origin(text, joint_name, xyz)
        tree = parse_tree(text, source)
        general = find_base(tree, efforts(text), source, base_kind, package_dirs, base, roller_angles, wheels,
                            passive)  # fmt: skip
        assert general is not None
        general = replace(general, moved=moved)
    if general is not None:
        for key, given in (("wheels", wheels), ("track", track), ("reference_offset", reference_offset)):
            if given is not None:
                raise RobotError(f"{key} applies to a differential drive, not to this {general.kind} base "
                                 f"({', '.join(general.wheel_joints)}); its F is the root link's origin")  # fmt: skip
        names: tuple[str, ...] = general.joints
        notes: list[str] = []
    else:
        if roller_angles:
            raise RobotError(f"{source}: roller_angles apply to a mecanum base, not to a differential drive")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            names = wheel_names(tree, source, wheels, package_dirs, base)
        notes = [str(w.message) for w in caught if issubclass(w.category, MobmanWarning)]
    passive = tuple(passive)
    suspension = tuple(j.name for name in names for j in reversed(ancestors(tree, name))
                       if j.type in ("prismatic", "revolute") and j.name not in passive
                       and j.name not in names)  # fmt: skip
    passive += tuple(dict.fromkeys(suspension))
    for name in passive:
        joint = tree.joint(name)
        if joint is None:
            raise RobotError(
                f"{source} has no joint {name!r} to make passive{name_hint(name, [j.name for j in tree.joints])}"
            )
        if joint.type == "fixed" or name in names:
            raise RobotError(f"{source}: joint {name!r} cannot be passive: it is {_base_role(general, name, names)}")
    kinds = []
    for joint in tree.joints:
        if joint.type == "fixed":
            continue
        if general is not None and joint.name in general.steering_joints:
            kinds.append((joint.name, "steering"))
        elif joint.name in names:
            kinds.append((joint.name, "continuous wheel"))
        elif joint.name in passive:
            kinds.append((joint.name, "passive"))
        elif joint.type == "continuous":
            # a continuous joint carried by an actuated joint is an arm joint; one on the base, a caster
            driven = _actuated_ancestor(tree, joint.name, passive) is not None
            kinds.append((joint.name, "continuous" if driven else "locked caster"))
        elif joint.type in ("revolute", "prismatic"):
            kinds.append((joint.name, joint.type))
        else:
            raise RobotError(
                f"{source}: joint {joint.name!r} is {joint.type}: only 1-DoF revolute, continuous or prismatic arm "
                "joints are supported (name it passive to lock it)"
            )
    found = _couplings(tree, dict(kinds), source, couplings)
    kinds = [(name, "follower" if any(c.follower == name for c in found) else kind) for name, kind in kinds]
    locked = [name for name, kind in kinds if kind in ("passive", "locked caster")]
    if reference_offset is not None and not (
        isinstance(reference_offset, numbers.Real)
        and not isinstance(reference_offset, bool)
        and math.isfinite(reference_offset)
    ):
        raise RobotError(f"reference_offset must be a finite number of metres, got {reference_offset!r}")
    model = _lock(_build(text, source), tree, locked)
    if general is not None:
        robot = _general_robot(tree, text, source, model, general, found, tuple(kinds), passive, suspension,
                               end_effector, package_dirs, wheel_radius, joint_friction, wheels, declared)  # fmt: skip
        robot = replace(robot, notes=robot.notes + _roller_notes(source, robot.base, roller_angles or {})
                        + _moved_notes(source, moved))  # fmt: skip
        for note in robot.notes:
            warnings.warn(note, MobmanWarning, stacklevel=2)
        return robot
    pair = (names[0], names[1])
    drive = find_drive(tree, model, pin.neutral(model), source, pair, wheel_radius, package_dirs, base, track)
    offset = 0.0 - drive.axle_x  # (not -axle_x: no negative zero)
    if reference_offset is not None and abs(reference_offset - offset) > OFFSET_TOL:
        if any(link.name == REFERENCE_LINK for link in tree.links):
            raise RobotError(f"{source} already has a link named {REFERENCE_LINK!r}")
        how, track_how = drive.radius_source, drive.track_source
        text = with_reference_link(text, tree.root, drive.axle_x + reference_offset, REFERENCE_LINK, REFERENCE_JOINT)
        model = _lock(_build(text, source), tree, locked)
        drive = find_drive(tree, model, pin.neutral(model), source, pair, drive.radius, package_dirs, base,
                           drive.track)  # fmt: skip
        drive = replace(drive, radius_source=how, track_source=track_how)
        if abs(drive.axle_x + reference_offset) > OFFSET_TOL:
            raise RobotError(
                f"{source}: the new reference link is {-drive.axle_x} m ahead of the axle, not {reference_offset}"
            )
        offset = float(reference_offset)
    pair = (drive.left, drive.right)
    reduced, arm, end_effector, rule = _reduced(model, pair, found, end_effector, tree.root, source)
    robot = Robot(
        name=tree.name,
        urdf=text,
        model=model,
        reduced_model=reduced,
        wheels=(Wheel(drive.left, drive.radius), Wheel(drive.right, drive.radius)),
        track=drive.track,
        reference_offset=offset,
        arm_joints=arm,
        end_effector=end_effector,
        params=None,
        source=source,
        package_dirs=package_dirs,
        joint_kinds=tuple(kinds),
        passive=passive,
        end_effector_rule=rule,
        wheel_radius_source=drive.radius_source,
        root_link=tree.root,
        couplings=found,
        joint_friction=bool(joint_friction),
        track_source=drive.track_source,
        suspension=tuple(dict.fromkeys(suspension)),
        wheels_rule="given" if wheels is not None else "found by the wheel rule",
        contacts=declared,
        notes=tuple(notes) + _guess_notes(source, drive) + _end_effector_notes(source, end_effector, rule),
        base=differential_base(drive.left, drive.right, drive.radius, drive.track, drive.axle_x),
        reductions=tree.reductions,
        coupled_transmissions=tree.coupled,
    )
    for note in robot.notes:
        warnings.warn(note, MobmanWarning, stacklevel=2)
    return robot


def _reduced(  # type: ignore[no-untyped-def]
    model: pin.Model, base_joints: Sequence[str], found, end_effector, root: str, source: str
) -> tuple[pin.Model, tuple[str, ...], str, str]:
    """The reduced model (the base's joints locked), the arm's actuated joints, the end effector and its rule."""
    reduced = pin.buildReducedModel(model, [model.getJointId(n) for n in base_joints], pin.neutral(model))
    followers = {c.follower for c in found}
    arm = tuple(reduced.names[jid] for jid in range(2, reduced.njoints) if reduced.names[jid] not in followers)
    if end_effector is None:
        end_effector, rule = _end_effector(reduced, root)
    else:
        if not isinstance(end_effector, str) or not reduced.existFrame(end_effector):
            frames = [f.name for f in reduced.frames]
            raise RobotError(f"{source} has no frame named {end_effector!r}{name_hint(str(end_effector), frames)}")
        rule = "given"
    return reduced, arm, end_effector, rule


def _general_robot(  # type: ignore[no-untyped-def]
    tree: UrdfTree,
    text,
    source,
    model,
    general: Base,
    found,
    kinds,
    passive,
    suspension,
    end_effector,
    package_dirs,
    wheel_radius,
    joint_friction,
    wheels,
    declared,
) -> Robot:
    """A :class:`Robot` on a base that is not a differential drive: every wheel and steering joint in ``model``."""
    if wheel_radius is not None:
        if not (isinstance(wheel_radius, (int, float)) and math.isfinite(wheel_radius) and wheel_radius > 0):
            raise RobotError(f"wheel_radius must be a positive number of metres, got {wheel_radius!r}")
        general = replace(general, wheels=tuple(replace(w, radius=float(wheel_radius)) for w in general.wheels))
    joint = model.joints[model.getJointId(ROOT_JOINT)]
    general = with_mobility(general, model, range(joint.idx_v, joint.idx_v + 3), source)
    reduced, arm, end_effector, rule = _reduced(model, general.joints, found, end_effector, tree.root, source)
    radius_source = "given (wheel_radius)" if wheel_radius is not None else "the wheels' shapes"
    return Robot(
        name=tree.name, urdf=text, model=model, reduced_model=reduced,
        wheels=tuple(Wheel(w.joint, w.radius, w.roller_angle) for w in general.wheels),  # type: ignore[arg-type]
        track=0.0, reference_offset=0.0, arm_joints=arm, end_effector=end_effector, params=None, source=source,
        package_dirs=package_dirs, joint_kinds=kinds, passive=passive, end_effector_rule=rule,
        wheel_radius_source=radius_source, root_link=tree.root, couplings=found, joint_friction=bool(joint_friction),
        track_source="", suspension=tuple(dict.fromkeys(suspension)), wheels_rule=general.rule, contacts=declared,
        notes=_end_effector_notes(source, end_effector, rule), base=general, reductions=tree.reductions,
        coupled_transmissions=tree.coupled,
    )  # fmt: skip


def _moved_notes(source: str, moved: Sequence[tuple[str, tuple[float, float, float], float]]) -> tuple[str, ...]:
    """What putting steered wheels on their steering axes changed (:attr:`mobman.robot.bases.Base.moved`)."""
    if not moved:
        return ()
    listed = ", ".join(f"{name} by {abs(trail) * 1e6:.3g} um" for name, _, trail in moved)
    return (
        f"{source}: steered wheels whose contact lay off their steering axis by less than 1 mm are put on it: "
        f"{listed} (a rounded angle, e.g. rpy 3.14 for pi, leaves such an offset; off the axis the steered "
        "kinematics would slip)",
    )


def _roller_notes(source: str, base: Base | None, given: Mapping[str, float]) -> tuple[str, ...]:
    """A warning where mecanum roller angles are the default: a URDF rarely models the rollers, and their
    handedness changes the wheel rates' signs."""
    wheels = base.wheels if base is not None else ()
    assumed = [w.joint for w in wheels if w.role == "swedish" and w.joint not in given]
    if not assumed:
        return ()
    return (
        f"{source}: the URDF models no rollers: the roller angles of {', '.join(assumed)} are assumed, the usual X "
        "arrangement's (+-45 deg by the wheel's quadrant); give them with roller_angles if the base differs",
    )


def _guess_notes(source: str, drive: DriveGeometry) -> tuple[str, ...]:
    """A warning where the wheel radius is a guess (a shape that is not round, a visual shape)."""
    if "guessed" in drive.radius_source or "not round" in drive.radius_source or "box" in drive.radius_source:
        return (
            f"{source}: the wheel radius {drive.radius:.4g} m is a guess ({drive.radius_source}); "
            "give it with wheel_radius= (--wheel-radius) if it is wrong",
        )
    return ()


def _declared_contacts(contacts: Sequence[str | Sequence[float]]) -> tuple[str | tuple[float, float], ...]:
    """Declared ground contacts, checked: link names or [x, y] points [m]."""
    if isinstance(contacts, str) or not isinstance(contacts, Sequence):
        raise RobotError(f"contacts must be a list of link names or [x, y] points, got {shown(contacts)}")
    out: list[str | tuple[float, float]] = []
    for i, item in enumerate(contacts):
        if isinstance(item, str):
            out.append(item)
            continue
        if (
            isinstance(item, Sequence)
            and len(item) == 2
            and all(isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v) for v in item)
        ):
            out.append((float(item[0]), float(item[1])))
            continue
        raise RobotError(f"contacts[{i}] must be a link name or an [x, y] point in metres, got {shown(item)}")
    return tuple(out)


SINGULAR_NOTE = " (on the axle: Eq. (3) is singular, F cannot move sideways; set reference_offset)"
NEAR_AXLE = 0.05
"""[m] a reference point closer than this to the wheel axle makes a path or waypoint platform's heading rate,
F's sideways speed over l_G (Eq. (3)), large: a warning suggests :func:`helpful_offset`."""


def near_axle_note(robot: Robot) -> str | None:
    """Why ``robot``'s reference point is too near its axle for a path or waypoint platform, or None."""
    l_g = robot.reference_offset + 0.0
    if abs(l_g) >= NEAR_AXLE or robot.params is not None:
        return None
    return (
        f"the reference point F is {abs(l_g) * 1e3:.3g} mm {'ahead of' if l_g >= 0 else 'behind'} the wheel axle "
        f"(l_G = {l_g:.4g} m): a path or waypoint platform turns F's sideways speed into a heading rate of that "
        f"speed over l_G (Eq. (3)), so its wheel speeds and forces grow as 1/l_G; set reference_offset = "
        f"{helpful_offset(robot):.4g} (m, half the track ahead: turning then costs the wheels no more than the "
        "sideways speed itself)"
    )


def helpful_offset(robot: Robot) -> float:
    """A reference offset [m] for path-following: half the track ahead of the axle.

    The heading rate that moves F sideways at v is v / l_G (Eq. (3)); the wheels' speeds from turning are
    (b / 2) v / l_G, no more than v when l_G >= b / 2.
    """
    return robot.track / 2.0


def _limit(value: float) -> str:
    return "-" if math.isinf(value) else f"{value:g}"


def robot_info(robot: Robot) -> str:
    """A plain-text report: reference point, wheels, end effector, masses, joints with their kinds, units and limits."""
    model = robot.model
    mass = sum(inertia.mass for inertia in model.inertias)
    l_g = robot.reference_offset + 0.0
    if robot.params is not None:
        where = "the arm mount point (base_link's origin), l_G of Table 1"
    elif robot.model.existFrame(REFERENCE_LINK):
        where = f"the frame {REFERENCE_LINK!r} added by reference_offset; root link {robot.root_link!r} hangs from it"
    else:
        where = f"the root link {robot.root_link!r}'s origin"
    if not robot.is_differential:
        return _general_info(robot)
    lines = [
        f"robot {robot.name} (from {robot.source})",
        f"total mass {mass:.3f} kg; planar root joint {ROOT_JOINT!r}: q[0:3] = x_F [m], y_F [m], phi [rad] of F",
        f"reference point F: {l_g:.4f} m ahead of the wheel axle's midpoint on the heading (l_G of Eq. (1)); "
        f"{where}"
        + (
            SINGULAR_NOTE
            if abs(l_g) < OFFSET_TOL
            else (
                f" (within {NEAR_AXLE * 100:g} cm of the axle: a path or waypoint platform needs large heading rates; "
                f"set reference_offset, e.g. {helpful_offset(robot):.4g} m)"
                if near_axle_note(robot)
                else ""
            )
        ),
        f"driven wheels: left {robot.wheels[0].joint!r}, right {robot.wheels[1].joint!r}; "
        f"radius {robot.wheels[0].radius:.4f} m ({robot.wheel_radius_source}), track {robot.track:.4f} m"
        + (f" ({robot.track_source})" if robot.track_source else "")
        + f"; wheels {robot.wheels_rule}",
        "base: differential drive; Campion's (delta_m, delta_s) = (2, 0); its wheels fixed standard wheels, powered",
        f"end effector: {robot.end_effector!r} ({robot.end_effector_rule})",
        *_joint_table(robot),
    ]
    lines += _joint_lines(robot)
    return "\n".join(lines)


def _joint_table(robot: Robot) -> list[str]:
    """The passive joints, every joint with its kind, mass, limits and units, the actuators, the limits that are
    missing and the joints' damping and friction: one table for every base."""
    model = robot.model
    named = [j for j in robot.passive if j not in robot.suspension]
    passive = ", ".join(named) if named else "none named"
    if robot.suspension:
        passive += f"; found (between the root link and a driven wheel: a suspension): {', '.join(robot.suspension)}"
    casters = ", ".join(n for n, k in robot.joint_kinds if k == "locked caster") or "none"
    width = max([28, *(len(name) + 1 for name, _ in robot.joint_kinds)])  # wide names widen the column
    lines = [
        f"passive joints (locked, not actuators): {passive}; locked casters: {casters}",
        f"{'joint':<{width}} {'kind':<17} {'mass [kg]':>9} {'lower':>9} {'upper':>9} {'velocity':>9} "
        f"{'effort':>9}  units",
    ]
    for name, kind in robot.joint_kinds:
        if name in robot.actuators:
            jid = model.getJointId(name)
            lim, units = robot.actuator_limits(name), robot.actuator_units(name)
            values = " ".join(f"{_limit(v):>9}" for v in (lim.lower, lim.upper, lim.velocity, lim.effort))
            lines.append(f"{name:<{width}} {kind:<17} {model.inertias[jid].mass:>9.3f} {values}  "
                         f"[{units.position}, {units.velocity}, {units.effort}]")  # fmt: skip
        elif kind == "follower":
            c = next(c for c in robot.couplings if c.follower == name)
            lines.append(f"{name:<{width}} {kind:<17} {'-':>9} {'-':>9} {'-':>9} {'-':>9} {'-':>9}  "
                         f"(q = {c.multiplier:g} q_{c.leader} + {c.offset:g}, {c.source})")  # fmt: skip
        else:
            lines.append(f"{name:<{width}} {kind:<17} {'-':>9} {'-':>9} {'-':>9} {'-':>9} {'-':>9}  (locked)")
    lines.append(f"actuators ({len(robot.actuators)}): {', '.join(robot.actuators)}")
    no_effort, no_velocity = robot.unlimited_actuators()
    if no_effort or no_velocity:
        lines.append(f"warning: no URDF effort limit: {', '.join(no_effort) or 'none'}; no velocity limit: "
                     f"{', '.join(no_velocity) or 'none'} (not checked)")  # fmt: skip
    rows = (*robot.base_actuators, *robot.driven_joints)
    damping, friction = robot.dissipation()
    listed = [f"{n} (d {d:g}, f {f:g})" for n, d, f in zip(rows, damping, friction) if d or f]
    if listed:
        lines.append(f"joint damping d [N m s/rad or N s/m] and friction f [N m or N] from the URDF, in the efforts "
                     f"as d v + f tanh(v / {V_EPS:g}): {', '.join(listed)}")  # fmt: skip
    elif not robot.joint_friction:
        lines.append("joint damping and friction: turned off (joint_friction=False)")
    return lines


def _general_info(robot: Robot) -> str:
    """:func:`robot_info` for a base that is not a differential drive: the base, its wheels' roles, the joints."""
    assert robot.base is not None
    mass = sum(inertia.mass for inertia in robot.model.inertias)
    lines = [
        f"robot {robot.name} (from {robot.source})",
        f"total mass {mass:.3f} kg; planar root joint {ROOT_JOINT!r}: q[0:3] = x_F [m], y_F [m], phi [rad] of F, "
        f"the root link {robot.root_link!r}'s origin",
        *robot.base.describe(),
        f"end effector: {robot.end_effector!r} ({robot.end_effector_rule})",
        *_joint_table(robot),
    ]
    lines += _joint_lines(robot)
    return "\n".join(lines)


def _joint_lines(robot: Robot) -> list[str]:
    lines = [
        *transmission_notes(robot),
        "limits: lower and upper position [rad or m], velocity [rad/s or m/s], effort [N m or N]; '-': none",
    ]
    lines.append(
        "flat, rigid ground: the dynamics keep the platform on it (gravity acts on the arm); the ground contact"
    )
    lines.append("(ZMP, tip-over margin, wheel and caster loads, friction usage) is analysed from the motion by")
    lines.append("mobman.analysis.contact; locked joints move with the body they belong to (their mass counts)")
    return lines


def transmission_notes(robot: Robot) -> list[str]:
    """What the URDF's transmissions change for motor sizing: the efforts and rates here are the joints'."""
    actuators = set(robot.actuators)
    by_n: dict[float, list[str]] = {}
    for name, n in robot.reductions:
        if name in actuators:
            by_n.setdefault(abs(n), []).append(name)
    lines = []
    if by_n:
        groups = "; ".join(f"|n| = {n:.6g}: {', '.join(names)}" for n, names in by_n.items())
        lines.append("transmissions: efforts and rates are the joints' (as the URDF's limits are); a motor behind a "
                     f"mechanical reduction n gives effort / |n| at |n| times the rate: {groups}")  # fmt: skip
    coupled = [name for name in robot.coupled_transmissions if name in actuators]
    if coupled:
        lines.append(f"transmissions couple {', '.join(coupled)} (several joints or actuators in one): their motors' "
                     "efforts mix these joints' efforts and are not computed here")  # fmt: skip
    return lines
