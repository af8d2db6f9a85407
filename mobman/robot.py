"""Load a robot: a URDF into Pinocchio with a planar root joint.

The root joint is a composite of a prismatic joint along world x, one along
world y and a revolute joint about z, so that its three coordinates and
velocities are the world-frame (x, y, phi) of ``base_link`` and their time
derivatives (nq = nv = 3). For the paper's robot ``base_link`` sits at F,
the arm mount point: the first three coordinates are the paper's
(x_F, y_F, phi).

Two models are built:

- ``model``: every joint of the URDF, the wheels included (continuous
  joints: nq = 2 as (cos, sin), nv = 1). This is formulation (b), whose
  no-slip constraints come from the wheel geometry.
- ``reduced_model``: the wheels locked, so that q = [x_F, y_F, phi,
  theta_1, theta_2] exactly, the paper's coordinates (formulation (a)).
  With massless wheels the two models have the same dynamics.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import Wheel
from mobman.description import paper_urdf
from mobman.errors import RobotError
from mobman.parameters import PAPER, PaperParameters
from mobman.wheel_detection import find_drive, parse_urdf

ROOT_JOINT = "root_joint"
PAPER_ARM_JOINTS = ("joint_1", "joint_2")
PAPER_WHEEL_JOINTS = ("wheel_left_joint", "wheel_right_joint")
END_EFFECTOR_FRAME = "end_effector"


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
        urdf: the URDF text.
        model: all joints, wheels included (formulation (b)).
        reduced_model: wheels locked; q = [x, y, phi, arm joints...] (formulation (a)).
        wheels: left then right driven wheel (joint name, radius [m]).
        track: distance between the wheel contact points b [m].
        reference_offset: l_G, how far ``base_link`` lies ahead of the wheel axle [m].
        arm_joints: the arm's joint names, in model order.
        end_effector: name of the end-effector frame.
        params: the paper's parameters when this is the paper's robot.
        source: where the URDF came from.
        package_dirs: where ``package://`` mesh paths are looked up (for the viewer).
        loaded_as: what :func:`load_robot` was given ("paper", an example name, a path).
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
    loaded_as: str = "paper"

    @property
    def actuators(self) -> tuple[str, ...]:
        """Actuator names: left wheel, right wheel, then the arm joints."""
        return (self.wheels[0].joint, self.wheels[1].joint, *self.arm_joints)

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


def _build(urdf: str) -> pin.Model:
    try:
        return pin.buildModelFromXML(urdf, planar_root_joint(), ROOT_JOINT)
    except (RuntimeError, ValueError) as exc:
        raise RobotError(f"URDF does not load into Pinocchio: {str(exc).splitlines()[0]}") from exc


EXAMPLE_ROBOTS = ("tiago", "tiago_no_hand")
"""Robots of example-robot-data that :func:`load_robot` knows by name."""


def _paper_robot(params: PaperParameters) -> Robot:
    urdf = paper_urdf(params)
    model = _build(urdf)
    wheel_ids = [model.getJointId(name) for name in PAPER_WHEEL_JOINTS]
    reduced = pin.buildReducedModel(model, wheel_ids, pin.neutral(model))
    if reduced.nq != 3 + len(PAPER_ARM_JOINTS) or reduced.nv != reduced.nq:
        raise RobotError(f"reduced model has nq={reduced.nq}, nv={reduced.nv}; expected 5 and 5")
    wheels = (Wheel(PAPER_WHEEL_JOINTS[0], params.r), Wheel(PAPER_WHEEL_JOINTS[1], params.r))
    return Robot(
        name="paper_mobile_manipulator",
        urdf=urdf,
        model=model,
        reduced_model=reduced,
        wheels=wheels,
        track=params.b,
        reference_offset=params.l_G,
        arm_joints=PAPER_ARM_JOINTS,
        end_effector=END_EFFECTOR_FRAME,
        params=params,
    )


def _example_robot_urdf(name: str) -> tuple[str, str]:
    """The URDF text and path of an example-robot-data robot (its meshes are package://example-robot-data/...)."""
    import example_robot_data

    try:
        path = example_robot_data.load(name).urdf
    except Exception as exc:  # the loader raises its own error types
        raise RobotError(f"example-robot-data cannot load {name!r}: {exc}") from exc
    return Path(path).read_text(encoding="utf-8"), str(path)


def load_robot(
    source: str | Path | None = None, *, wheels: Sequence[str] | None = None, params: PaperParameters = PAPER
) -> Robot:
    """Load a differential-drive mobile manipulator with a planar root joint.

    Args:
        source: None for the paper's robot (Tables 1 and 2, built from
            :func:`mobman.description.paper_urdf`, identical to the committed
            ``urdf/paper_robot.urdf``); a name of :data:`EXAMPLE_ROBOTS`; or a URDF file path.
        wheels: the driven wheels' joint names (left, right), to override the search.
        params: the paper robot's parameters (only with ``source=None``).

    F, the reference point of the platform kinematics, is the root link's
    origin; its coordinates are the first three of q. Arm joints are every
    other revolute or prismatic joint; continuous joints that are not
    wheels (casters) are locked.
    """
    if source is None or str(source) == "paper":
        return _paper_robot(params)
    if str(source) in EXAMPLE_ROBOTS:
        text, where = _example_robot_urdf(str(source))
    else:
        path = Path(source)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            known = ", ".join(EXAMPLE_ROBOTS)
            raise RobotError(
                f"cannot read robot {str(source)!r}: {exc.strerror or exc} (known names: {known})"
            ) from exc
        where = str(path)
    # package://pkg/... resolves below one of these: the file's folder and its ancestors.
    folders = tuple(str(p) for p in Path(where).resolve().parents[:5])
    return dataclasses.replace(robot_from_urdf(text, where, wheels, folders), loaded_as=str(source))


def robot_from_urdf(
    text: str, source: str = "URDF", wheels: Sequence[str] | None = None, package_dirs: tuple[str, ...] = ()
) -> Robot:
    """A :class:`Robot` from URDF text (see :func:`load_robot`)."""
    urdf = parse_urdf(text, source)
    model = _build(text)
    drive = find_drive(urdf, model, source, wheels)
    if drive.passive:
        ids = [model.getJointId(n) for n in drive.passive]
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    wheel_ids = [model.getJointId(n) for n in (drive.left, drive.right)]
    reduced = pin.buildReducedModel(model, wheel_ids, pin.neutral(model))
    arm = []
    for jid in range(2, reduced.njoints):
        joint = reduced.joints[jid]
        if joint.nq != 1 or joint.nv != 1:
            raise RobotError(
                f"joint {reduced.names[jid]!r} has nq={joint.nq}, nv={joint.nv}: only 1-DoF revolute or prismatic "
                "arm joints are supported"
            )
        arm.append(reduced.names[jid])
    frames = [f.name for f in reduced.frames]
    end = next((n for n in ("end_effector", "arm_tool_link", "ee_link", "tool0") if n in frames), frames[-1])
    radius = drive.radius
    return Robot(
        name=urdf.robot.name,
        urdf=text,
        model=model,
        reduced_model=reduced,
        wheels=(Wheel(drive.left, radius), Wheel(drive.right, radius)),
        track=drive.track,
        reference_offset=0.0 - drive.axle_x,  # (not -axle_x: no negative zero)
        arm_joints=tuple(arm),
        end_effector=end,
        params=None,
        source=source,
        package_dirs=package_dirs,
    )


SINGULAR_NOTE = "  (on the axle: Eq. (3) is singular, F cannot move sideways)"


def robot_info(robot: Robot) -> str:
    """A plain-text report: wheels (radius, track, reference point), masses, joints with their limits."""
    model = robot.model
    mass = sum(inertia.mass for inertia in model.inertias)
    lines = [
        f"robot {robot.name} (from {robot.source})",
        f"total mass {mass:.3f} kg; planar root joint {ROOT_JOINT!r}: q[0:3] = x, y, phi of the root link's origin F",
        f"driven wheels: left {robot.wheels[0].joint!r}, right {robot.wheels[1].joint!r}; "
        f"radius {robot.wheels[0].radius:.4f} m, track {robot.track:.4f} m",
        f"reference point F: the root link's origin, {robot.reference_offset + 0.0:.4f} m ahead of the "
        "wheel axle" + (SINGULAR_NOTE if abs(robot.reference_offset) < 1e-9 else ""),
        f"{'joint':<28} {'type':<14} {'mass [kg]':>10} {'effort limit':>13} {'velocity limit':>15}",
    ]
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        name = model.names[jid]
        role = "wheel" if name in (w.joint for w in robot.wheels) else ("root" if name == ROOT_JOINT else "actuated")
        kind = joint.shortname().replace("JointModel", "")
        if role == "root":
            effort = velocity = "-"
        else:
            effort = f"{model.effortLimit[joint.idx_v]:g}"
            velocity = f"{model.velocityLimit[joint.idx_v]:g}"
        lines.append(
            f"{name:<28} {kind + ' ' + role:<14} {model.inertias[jid].mass:>10.3f} {effort:>13} {velocity:>15}"
        )
    lines.append(f"actuators ({len(robot.actuators)}): {', '.join(robot.actuators)}")
    lines.append("casters and passive continuous joints are locked (ignored, as in the paper); the platform stays on")
    lines.append("flat ground: no tipping and no vertical wheel loads are modelled; gravity acts on the arm")
    return "\n".join(lines)
