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


Column = Arr | float
"""One coordinate of the carried point over every configuration (N,), or a constant while no joint has moved it."""


def _sum(terms: list[tuple[float, Column]], constant: float) -> Column:
    """constant + sum of coefficient * value, leaving out zero coefficients (an exact 0 adds nothing)."""
    out: Column = constant
    for k, value in terms:
        if k != 0.0:
            out = out + (value if k == 1.0 else -value if k == -1.0 else k * value)
    return out


def _turn(p: list[Column], axis: Arr, c: Arr, s: Arr) -> list[Column]:
    """The point's coordinates turned about a unit axis by angles given as cos, sin (N,)."""
    i = int(np.argmax(np.abs(axis)))
    if abs(axis[i]) == 1.0:  # a coordinate axis (+-x, y or z): turn the other two coordinates
        j, k = (i + 1) % 3, (i + 2) % 3
        s = s if axis[i] > 0 else -s
        out = list(p)
        out[j] = c * p[j] - s * p[k]
        out[k] = s * p[j] + c * p[k]
        return out
    along = _sum([(float(axis[m]), p[m]) for m in range(3)], 0.0)  # Rodrigues' formula
    cross = (axis[1] * p[2] - axis[2] * p[1], axis[2] * p[0] - axis[0] * p[2], axis[0] * p[1] - axis[1] * p[0])
    return [c * (p[m] - along * axis[m]) + s * cross[m] + along * axis[m] for m in range(3)]


class FrameChain:
    """The chain from the world to one frame of a model, read once; :meth:`positions` for many configurations.

    The frame's origin is carried from the leaf to the root, p <- M_j X_j(q_j) p, one coordinate array at a
    time: points only, no rotation matrices per state, and a placement's zero entries (most of a URDF's
    quarter turns) cost nothing.
    """

    def __init__(self, model: pin.Model, frame: str) -> None:
        self.model, self.frame_id = model, model.getFrameId(frame)
        target = model.frames[self.frame_id]
        self.origin = tuple(float(x) for x in target.placement.translation)
        chain = _chain(model, target.parentJoint)
        self.steps = None if chain is None else [
            (kind, axis, iq, None if np.array_equal(m.rotation, np.eye(3)) else m.rotation.copy(), m.translation.copy())
            for m, kind, axis, iq in reversed(chain)
        ]  # fmt: skip

    def positions(self, q: Arr) -> Arr:
        """World position [m] of the frame for configurations (N, nq): shape (N, 3)."""
        q = np.asarray(q, dtype=float)
        n = len(q)
        out = np.empty((n, 3))
        if self.steps is None:  # a joint the chain does not know: Pinocchio, state by state
            data = self.model.createData()
            for i, qi in enumerate(q):
                pin.framesForwardKinematics(self.model, data, qi)
                out[i] = data.oMf[self.frame_id].translation
            return out
        p: list[Column] = list(self.origin)
        for kind, axis, iq, rotation, translation in self.steps:
            if kind == "P":
                p = [p[m] + axis[m] * q[:, iq] if axis[m] != 0.0 else p[m] for m in range(3)]
            elif kind == "R":
                p = _turn(p, axis, np.cos(q[:, iq]), np.sin(q[:, iq]))
            else:  # "C": (cos, sin) stored
                p = _turn(p, axis, q[:, iq], q[:, iq + 1])
            if rotation is not None:
                p = [_sum([(float(rotation[m, k]), p[k]) for k in range(3)], 0.0) for m in range(3)]
            p = [p[m] + translation[m] if translation[m] != 0.0 else p[m] for m in range(3)]
        for m in range(3):
            out[:, m] = p[m]
        return out


def frame_positions(model: pin.Model, frame: str, q: Arr) -> Arr:
    """World position [m] of ``frame`` for configurations (N, nq): shape (N, 3) (:class:`FrameChain`)."""
    return FrameChain(model, frame).positions(q)
