"""World positions of one frame for many configurations at once.

Pinocchio computes forward kinematics one configuration per call. Along a
motion only the chain from the root to the frame matters; when its joints
are 1-DoF revolute or prismatic joints (about x, y, z or any fixed axis, also
continuous ones stored as (cos, sin)), or composites of them (the planar root
PX + PY + RZ), the frame's placement is a product of constant placements and
elementary rotations or translations:

    oMf(q) = prod_j (M_j  X_j(q_j)) * M_frame,

which NumPy evaluates for every configuration in one pass per joint
(Rodrigues' formula for rotations). Other joint types fall back to a loop of
``pin.framesForwardKinematics``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

Arr = NDArray[np.float64]

_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]), "Z": np.array([0.0, 0.0, 1.0])}


def _elementary(joint, idx_q: int) -> tuple[str, Arr, int] | None:
    """("R" or "P" or "C" (revolute stored as cos, sin), unit axis, q index) of a 1-DoF joint, or None."""
    name = joint.shortname().replace("JointModel", "")
    if name in ("RevoluteUnaligned", "PrismaticUnaligned", "RevoluteUnboundedUnaligned"):
        kind = {"RevoluteUnaligned": "R", "PrismaticUnaligned": "P", "RevoluteUnboundedUnaligned": "C"}[name]
        return kind, np.asarray(joint.extract().axis, dtype=float), idx_q
    if len(name) == 2 and name[0] in "RP" and name[1] in _AXES:
        return name[0], _AXES[name[1]], idx_q
    if len(name) == 4 and name[:3] == "RUB" and name[3] in _AXES:
        return "C", _AXES[name[3]], idx_q
    return None


def _chain(model: pin.Model, joint_id: int) -> list[tuple[pin.SE3, str, Arr, int]] | None:
    """The chain from the universe to ``joint_id`` as (placement, kind, axis, q index) steps, or None."""
    steps: list[tuple[pin.SE3, str, Arr, int]] = []
    while joint_id > 0:
        joint = model.joints[joint_id]
        placement = model.jointPlacements[joint_id]
        if joint.shortname() == "JointModelComposite":
            composite = joint.extract()
            parts = []
            offset = joint.idx_q
            for k, sub in enumerate(composite.joints):
                step = _elementary(sub, offset)
                if step is None or sub.nq != (2 if step[0] == "C" else 1):
                    return None
                inner = composite.jointPlacements[k]
                parts.append((placement * inner if k == 0 else inner, *step))
                offset += sub.nq
            steps[:0] = parts
        else:
            step = _elementary(joint, joint.idx_q)
            if step is None:
                return None
            steps.insert(0, (placement, *step))
        joint_id = model.parents[joint_id]
    return steps


def _rotate(p: Arr, axis: Arr, c: Arr, s: Arr) -> Arr:
    """Points (N, 3) turned about a unit axis by angles given as cos, sin (N,)."""
    i = int(np.argmax(np.abs(axis)))
    if abs(axis[i]) == 1.0:  # a coordinate axis (+-x, y or z): turn the other two coordinates
        j, k = (i + 1) % 3, (i + 2) % 3
        s = s if axis[i] > 0 else -s
        out = p.copy()
        out[:, j] = c * p[:, j] - s * p[:, k]
        out[:, k] = s * p[:, j] + c * p[:, k]
        return out
    along = (p @ axis)[:, None] * axis  # Rodrigues' formula
    return c[:, None] * (p - along) + s[:, None] * np.cross(axis, p) + along


def frame_positions(model: pin.Model, frame: str, q: Arr) -> Arr:
    """World position [m] of ``frame`` for configurations (N, nq): shape (N, 3).

    The frame's origin is carried from the leaf to the root: p <- M_j X_j(q_j) p,
    points only, no rotation matrices per state.
    """
    q = np.asarray(q, dtype=float)
    fid = model.getFrameId(frame)
    target = model.frames[fid]
    steps = _chain(model, target.parentJoint)
    n = len(q)
    if steps is None:
        data = model.createData()
        out = np.empty((n, 3))
        for i, qi in enumerate(q):
            pin.framesForwardKinematics(model, data, qi)
            out[i] = data.oMf[fid].translation
        return out
    p = np.broadcast_to(target.placement.translation, (n, 3))
    for placement, kind, axis, iq in reversed(steps):
        if kind == "P":
            p = p + q[:, iq, None] * axis
        elif kind == "R":
            p = _rotate(p, axis, np.cos(q[:, iq]), np.sin(q[:, iq]))
        else:  # "C": (cos, sin) stored
            p = _rotate(p, axis, q[:, iq], q[:, iq + 1])
        if not np.array_equal(placement.rotation, np.eye(3)):
            p = p @ placement.rotation.T
        p = p + placement.translation
    return p
