"""Rolling-without-slipping constraints of wheels on flat ground.

A wheel of radius r turns about its joint axis, kept horizontal, with its
centre at the joint origin. Its ground-contact point C lies at d = -r n below
the centre (n: the ground normal, world z). The wheel rolls without slipping
when the material point of the wheel at C has zero velocity in the ground
plane:

    v_C = v_centre + omega x d = J_lin v - skew(d) J_ang v,

with J the wheel joint's Jacobian in LOCAL_WORLD_ALIGNED. The two
ground-plane rows of that map are the wheel's rows of A(q): world x and
world y of the contact velocity [m/s]. (Only in the wheel's heading frame do
they split into rolling along the wheel and sliding across it.) With
Eq. (14), M a + V = E tau - A^T lambda, -(lambda[2i], lambda[2i + 1]) is the
world (x, y) force [N] the ground exerts on wheel i at its contact point.
Two wheels on one axle give the same sideways row: the stacked A(q) is then
rank-deficient by one, which the orthogonal complement handles (only the
sum of the two sideways forces is determined).

This is the general path: any model, one Jacobian computation per state.
:class:`constraints.PlanarRollingConstraint` builds the same rows from the
wheel geometry for all states at once when the wheels sit on a planar
root's body.

The drift term is the ground-plane part of the contact point's acceleration
at zero joint acceleration: a_centre (classical) + alpha x d, d being fixed
in the world while the wheel stays upright.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints.errors import ModelError, ShapeError
from constraints.pfaffian import PfaffianConstraint


@dataclass(frozen=True)
class Wheel:
    """A wheel: its Pinocchio joint name and its radius r [m]."""

    joint: str
    radius: float


def _skew(d: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])


class RollingWheelConstraint(PfaffianConstraint):
    """No-slip rows, 2 per wheel: world x and world y of the contact velocity [m/s] (module docstring)."""

    def __init__(self, model: pin.Model, wheels: Sequence[Wheel]) -> None:
        if not wheels:
            raise ModelError("a rolling-wheel constraint needs at least one wheel")
        self.model = model
        self.data = model.createData()
        self.nq, self.nv = model.nq, model.nv
        self.wheels = tuple(wheels)
        self._ids = []
        self._offsets = []
        for w in self.wheels:
            if not model.existJointName(w.joint):
                raise ModelError(f"wheel joint {w.joint!r} is not in the model")
            if not (np.isfinite(w.radius) and w.radius > 0):
                raise ModelError(f"wheel {w.joint!r} has radius {w.radius!r}; it must be positive and finite")
            self._ids.append(model.getJointId(w.joint))
            self._offsets.append(np.array([0.0, 0.0, -w.radius]))
        self._skews = [_skew(d) for d in self._offsets]

    @property
    def size(self) -> int:
        return 2 * len(self.wheels)

    def _check(self, q: NDArray[np.float64], v: NDArray[np.float64] | None = None) -> None:
        if q.shape != (self.nq,):
            raise ShapeError(f"q must have shape ({self.nq},), got {q.shape}")
        if v is not None and v.shape != (self.nv,):
            raise ShapeError(f"v must have shape ({self.nv},), got {v.shape}")

    def matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        q = np.asarray(q, dtype=float)
        self._check(q)
        pin.computeJointJacobians(self.model, self.data, q)
        rows = np.empty((self.size, self.nv))
        for i, (jid, skew_d) in enumerate(zip(self._ids, self._skews)):
            jac = pin.getJointJacobian(self.model, self.data, jid, pin.LOCAL_WORLD_ALIGNED)
            rows[2 * i : 2 * i + 2] = jac[:2] - skew_d[:2] @ jac[3:]
        return rows

    def drift(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        self._check(q, v)
        pin.forwardKinematics(self.model, self.data, q, v, np.zeros(self.nv))
        out = []
        for jid, d in zip(self._ids, self._offsets):
            acc = pin.getClassicalAcceleration(self.model, self.data, jid, pin.LOCAL_WORLD_ALIGNED)
            contact = acc.linear + np.cross(acc.angular, d)
            out.append(contact[:2])
        return np.concatenate(out)
