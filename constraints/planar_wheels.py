"""Rolling rows of a planar-root robot from its wheel geometry, for all states at once.

When every wheel is mounted on the body of a planar root joint (world-frame
coordinates x, y, phi, as in :mod:`constraints.heading`), a wheel's contact
velocity depends only on the heading and on the wheel geometry in the root
frame, never on the rest of the robot. For a wheel of radius r with centre c
and unit spin axis a (both in the root frame, a horizontal) spinning at
theta_dot, the contact point C = centre - r z has, in the heading frame,

    v_C = R(phi)^T (x_dot, y_dot) + phi_dot z x c + theta_dot a x (-r z)
        = (forward - phi_dot c_y - r a_y theta_dot,  leftward + phi_dot c_x + r a_x theta_dot),

and world x, world y of v_C = R(phi) of that: A(q) = W(phi) A_h T(phi) with a
constant A_h. These are the same rows as :class:`RollingWheelConstraint`
derives from the wheel Jacobians (the general path), with no per-state Pinocchio call.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints.errors import ModelError, ShapeError
from constraints.heading import HeadingFrame
from constraints.pfaffian import PfaffianConstraint
from constraints.wheels import Wheel

Arr = NDArray[np.float64]

AXIS_TOL = 1e-9
"""Largest vertical component [-] of a unit wheel axis still taken as horizontal."""


def planar_root_joint() -> pin.JointModelComposite:
    """The root joint :meth:`PlanarRollingConstraint.from_model` expects: world-frame (x, y, phi), PX + PY + RZ."""
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    return root


@dataclass(frozen=True)
class WheelGeometry:
    """A wheel on the root body.

    Attributes:
        centre: wheel centre in the root frame (x forward, y left, z up) [m].
        axis: unit spin axis in the root frame, horizontal; a positive rate turns the wheel about it.
        radius: r [m].
        velocity: the wheel joint's velocity index in the model.
    """

    centre: tuple[float, float, float]
    axis: tuple[float, float, float]
    radius: float
    velocity: int


class PlanarRollingConstraint(PfaffianConstraint):
    """No-slip rows of wheels on a planar root's body, 2 per wheel: world x and world y of the contact velocity.

    A(q) v for wheel i is the world-frame (x, y) velocity [m/s] of the wheel's
    material point at its ground contact. With M a + V = E tau - A^T lambda
    (Eq. (14)), -(lambda[2i], lambda[2i + 1]) is the ground-plane force [N]
    the ground exerts on wheel i, in world x and y. Two wheels on one axle share
    their sideways row: only the sum of their sideways forces is determined
    (``inverse_dynamics`` returns the minimum-norm split).

    Args:
        nq, nv: the model's sizes.
        root_q: configuration index of the root's x (y and phi follow).
        root_v: velocity index of the root's x_dot (y_dot and phi_dot follow); world-frame velocities.
        wheels: the wheels' geometry.
    """

    def __init__(self, nq: int, nv: int, root_q: int, root_v: int, wheels: Sequence[WheelGeometry]) -> None:
        if not wheels:
            raise ModelError("a rolling-wheel constraint needs at least one wheel")
        if not (0 <= root_q <= nq - 3 and 0 <= root_v <= nv - 3):
            raise ShapeError(f"planar root at q[{root_q}], v[{root_v}] does not fit nq={nq}, nv={nv}")
        self.nq, self.nv = int(nq), int(nv)
        self.wheels = tuple(wheels)
        a_h = np.zeros((2 * len(self.wheels), self.nv))
        x, y, turn = root_v, root_v + 1, root_v + 2
        for i, w in enumerate(self.wheels):
            centre, axis = np.asarray(w.centre, dtype=float), np.asarray(w.axis, dtype=float)
            if centre.shape != (3,) or axis.shape != (3,) or not np.all(np.isfinite(np.r_[centre, axis])):
                raise ShapeError(f"wheel {i}: centre {w.centre} and axis {w.axis} must be finite 3-vectors")
            if abs(np.linalg.norm(axis) - 1.0) > AXIS_TOL or abs(axis[2]) > AXIS_TOL:
                raise ModelError(f"wheel {i}: axis {w.axis} must be a horizontal unit vector")
            if not (np.isfinite(w.radius) and w.radius > 0):
                raise ModelError(f"wheel {i} has radius {w.radius!r}; it must be positive and finite")
            if not (0 <= w.velocity < self.nv) or w.velocity in (x, y, turn):
                raise ShapeError(f"wheel {i}: velocity index {w.velocity} is not a wheel joint's (nv={self.nv})")
            rows = a_h[2 * i : 2 * i + 2]
            rows[0, x], rows[0, turn], rows[0, w.velocity] = 1.0, -centre[1], -w.radius * axis[1]
            rows[1, y], rows[1, turn], rows[1, w.velocity] = 1.0, centre[0], w.radius * axis[0]
        self._frame = HeadingFrame(x, y, root_q + 2, turn, a_h, row_pairs=range(0, a_h.shape[0], 2))
        self.heading_frame = self._frame

    @classmethod
    def from_model(cls, model: pin.Model, root_joint: str, wheels: Sequence[Wheel]) -> PlanarRollingConstraint:
        """The wheels' geometry read from a Pinocchio model.

        ``root_joint`` must have world-frame planar coordinates (x, y, phi), e.g. the composite
        PX + PY + RZ, and each wheel a 1-DoF revolute joint whose parent is the root joint;
        raises :class:`ModelError` otherwise (then use :class:`RollingWheelConstraint`).
        """
        if not model.existJointName(root_joint):
            raise ModelError(f"root joint {root_joint!r} is not in the model")
        root = model.getJointId(root_joint)
        joint = model.joints[root]
        if joint.nq != 3 or joint.nv != 3:
            raise ModelError(
                f"root joint {root_joint!r} has nq={joint.nq}, nv={joint.nv}; a planar (x, y, phi) root has 3"
            )
        data = model.createData()
        q = pin.neutral(model)
        q[joint.idx_q : joint.idx_q + 3] = (0.3, -0.2, 0.7)  # a generic pose to check the coordinates
        pin.computeJointJacobians(model, data, q)
        jac = pin.getJointJacobian(model, data, root, pin.LOCAL_WORLD_ALIGNED)[:, joint.idx_v : joint.idx_v + 3]
        expected = np.zeros((6, 3))
        expected[0, 0] = expected[1, 1] = expected[5, 2] = 1.0
        moved = data.oMi[root]
        rz = pin.utils.rotate("z", 0.7)
        if not (np.allclose(jac, expected, atol=1e-12) and np.allclose(moved.rotation, rz, atol=1e-12)):
            raise ModelError(f"root joint {root_joint!r} does not have world-frame (x, y, phi) coordinates")
        geometry = []
        for w in wheels:
            if not model.existJointName(w.joint):
                raise ModelError(f"wheel joint {w.joint!r} is not in the model")
            jid = model.getJointId(w.joint)
            if model.parents[jid] != root or model.joints[jid].nv != 1:
                raise ModelError(f"wheel joint {w.joint!r} must be a 1-DoF joint mounted on the root joint's body")
            idx = model.joints[jid].idx_v
            column = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)[:, idx]
            in_root = moved.inverse() * data.oMi[jid]
            if np.linalg.norm(column[:3]) > 1e-12 or abs(np.linalg.norm(column[3:]) - 1.0) > 1e-12:
                raise ModelError(f"wheel joint {w.joint!r} is not a revolute joint about its origin")
            axis = moved.rotation.T @ column[3:]
            geometry.append(WheelGeometry(tuple(in_root.translation), tuple(axis), w.radius, idx))
        return cls(model.nq, model.nv, joint.idx_q, joint.idx_v, geometry)

    @property
    def size(self) -> int:
        return 2 * len(self.wheels)

    def matrix(self, q: Arr) -> Arr:
        return self.matrices(self._stack(q, self.nq, "q"))[0]

    def drift(self, q: Arr, v: Arr) -> Arr:
        return self.drifts(self._stack(q, self.nq, "q"), self._stack(v, self.nv, "v"))[0]

    def null_space(self, q: Arr) -> Arr:
        return self.null_spaces(self._stack(q, self.nq, "q"))[0]

    def matrices(self, qs: Arr) -> Arr:
        return self._frame.matrices(np.asarray(qs, dtype=float))

    def drifts(self, qs: Arr, vs: Arr) -> Arr:
        return self._frame.drifts(np.asarray(qs, dtype=float), np.asarray(vs, dtype=float))

    def null_spaces(self, qs: Arr, matrices: Arr | None = None) -> Arr:
        """S(q) = T(phi)^T S_h, orthonormal (``matrices`` is not needed)."""
        return self._frame.null_spaces(np.asarray(qs, dtype=float))

    @staticmethod
    def _stack(x: Arr, n: int, name: str) -> Arr:
        x = np.asarray(x, dtype=float)
        if x.shape != (n,):
            raise ShapeError(f"{name} must have shape ({n},), got {x.shape}")
        return x[None]
