"""Payloads: a rigid body carried by a link, added to both Pinocchio models of a robot.

A payload is a mass [kg] with its centre of mass ``com`` [m] given in the
frame of a link (by default the robot's end-effector frame) and an optional
rotational inertia about that centre of mass, in the same frame's axes
[kg m^2]. It is welded to the frame's parent joint, so it moves with that
joint's body and adds its mass and inertia to the Lagrangian of Eq. (12)
(and, for 3-D arms, to the gravity load of the hub torques).
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from mobman.errors import RobotError
from mobman.robot.robot import Robot
from mobman.robot.urdf_tree import MOMENT_ATOL, MOMENT_RTOL


@dataclass(frozen=True)
class Payload:
    """A rigid body attached to a link.

    Attributes:
        mass: [kg], zero or more.
        link: the frame it is attached to (a link, joint or fixed frame of the URDF); None: the end effector.
        com: its centre of mass in that frame [m].
        inertia: (ixx, ixy, ixz, iyy, iyz, izz) about the centre of mass, in the frame's axes [kg m^2];
            zeros make a point mass.
    """

    mass: float
    link: str | None = None
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def inertia_matrix(values: Sequence[float]) -> np.ndarray:
    """The symmetric 3 x 3 matrix of (ixx, iyy, izz) or (ixx, ixy, ixz, iyy, iyz, izz) [kg m^2]."""
    v = [float(x) for x in values]
    if len(v) == 3:
        v = [v[0], 0.0, 0.0, v[1], 0.0, v[2]]
    if len(v) != 6:
        raise RobotError(f"payload inertia must give 3 or 6 values, got {len(v)}: {list(values)}")
    ixx, ixy, ixz, iyy, iyz, izz = v
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _check(payload: Payload) -> np.ndarray:
    if not (np.isfinite(payload.mass) and payload.mass >= 0):
        raise RobotError(f"payload mass must be zero or positive and finite, got {payload.mass!r} kg")
    if len(payload.com) != 3 or not np.all(np.isfinite(payload.com)):
        raise RobotError(f"payload com must be three finite numbers [m], got {list(payload.com)}")
    inertia = inertia_matrix(payload.inertia)
    if not np.all(np.isfinite(inertia)):
        raise RobotError(f"payload inertia must be finite, got {list(payload.inertia)} kg m^2")
    rounding = MOMENT_RTOL * float(np.max(np.abs(np.diag(inertia)))) + MOMENT_ATOL  # the URDF reader's rule
    try:
        eig = np.linalg.eigvalsh(inertia)
    except np.linalg.LinAlgError:  # values so large that the decomposition overflows
        raise RobotError(f"payload inertia {list(payload.inertia)} kg m^2 is too large to use") from None
    if eig[0] < -max(rounding, 1e-12 * abs(eig[-1])):
        raise RobotError(f"payload inertia must be positive semi-definite, got {list(payload.inertia)} kg m^2")
    return inertia


def _body(mass: float, inertia: np.ndarray) -> pin.Inertia:
    """The payload's spatial inertia about its centre of mass.

    Diagonal moments below zero by rounding (accepted by :func:`_check`, as the URDF reader accepts them) are
    taken as zero: ``pin.Inertia`` refuses any negative diagonal moment, and the change is within that rounding.
    """
    moments = inertia.copy()
    np.fill_diagonal(moments, np.maximum(np.diag(moments), 0.0))
    return pin.Inertia(mass, np.zeros(3), moments)


def _attach(model: pin.Model, link: str, payload: Payload, inertia: np.ndarray) -> pin.Model:
    """A copy of ``model`` with the payload added to the parent joint of frame ``link``."""
    out = pin.Model(model)
    frame = out.frames[out.getFrameId(link)]
    body = _body(payload.mass, inertia)
    com_in_frame = pin.SE3(np.eye(3), np.asarray(payload.com, dtype=float))
    out.appendBodyToJoint(frame.parentJoint, body, frame.placement * com_in_frame)
    return out


def attach_payload(robot: Robot, payload: Payload) -> Robot:
    """A new :class:`Robot` whose ``model`` and ``reduced_model`` carry ``payload`` (``robot`` is unchanged).

    Raises :class:`RobotError` for a frame the robot does not have or a bad mass, centre of mass or inertia.
    """
    inertia = _check(payload)
    link = robot.end_effector if payload.link is None else payload.link
    for model in (robot.model, robot.reduced_model):
        if not model.existFrame(link):
            close = difflib.get_close_matches(link, sorted({f.name for f in model.frames}), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise RobotError(f"payload link {link!r}: {robot.name} has no such frame{hint}")
    record = {"mass": payload.mass, "link": link, "com": list(payload.com), "inertia": list(payload.inertia)}
    return dataclasses.replace(
        robot,
        model=_attach(robot.model, link, payload, inertia),
        reduced_model=_attach(robot.reduced_model, link, payload, inertia),
        payloads=(*robot.payloads, record),
    )
