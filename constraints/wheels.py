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

A Swedish (mecanum or omni) wheel carries free rollers on its rim: the
contact point may slide along the direction the rollers roll, and only the
component of v_C along the roller axis u is constrained (Campion, Bastin and
d'Andrea-Novel, 1996, the Swedish wheel): one row, u^T v_C. With a the
wheel's spin axis and f = z x a its rolling direction (both horizontal),
u = cos(gamma) a + sin(gamma) f, gamma the roller angle between the roller
axis and the spin axis: 45 degrees for mecanum wheels (the sign gives the
handedness), 90 degrees for omni wheels (rollers across the rim). gamma = 0
would leave the wheel's spin unconstrained and is refused. -lambda of that
row is the ground's force [N] along u. Its drift adds u_dot^T v_C, u turning
with the wheel's yaw rate omega_z: u_dot = omega_z z x u.

A steered wheel (a vertical steering joint above the wheel joint) and an
off-centred caster (the steering axis beside the wheel centre) need nothing
more: the wheel Jacobian carries the steering joint's column, so the same two
rows hold, and the steering rate enters the contact velocity through the
caster offset.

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

ROLLER_TOL = 1e-6
"""Smallest |sin(gamma)| [-] of a Swedish wheel's roller angle: below it the rollers would leave the spin free."""


@dataclass(frozen=True)
class Wheel:
    """A wheel: its Pinocchio joint name, its radius r [m] and, for a Swedish wheel, its roller angle.

    Attributes:
        joint: the wheel's revolute joint (its spin).
        radius: r [m].
        roller_angle: None for a standard wheel (two rows: no rolling slip, no sideways slip); for a
            Swedish wheel the angle gamma [rad] between the roller axis and the spin axis (module
            docstring): +-pi/4 for mecanum wheels, pi/2 for omni wheels (one row).
    """

    joint: str
    radius: float
    roller_angle: float | None = None

    @property
    def rows(self) -> int:
        """How many rows of A(q) the wheel gives."""
        return 2 if self.roller_angle is None else 1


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
            if w.roller_angle is not None and not (
                np.isfinite(w.roller_angle) and abs(np.sin(w.roller_angle)) > ROLLER_TOL
            ):
                raise ModelError(
                    f"wheel {w.joint!r} has roller angle {w.roller_angle!r} rad; a Swedish wheel's rollers must "
                    "be at an angle to its spin axis (pi/4 for mecanum, pi/2 for omni wheels)"
                )
            jid = model.getJointId(w.joint)
            if model.joints[jid].nv != 1:
                nv = model.joints[jid].nv
                raise ModelError(f"wheel joint {w.joint!r} has {nv} velocities; a wheel spins about one")
            self._ids.append(jid)
            self._offsets.append(np.array([0.0, 0.0, -w.radius]))
        self._skews = [_skew(d) for d in self._offsets]
        self._first = np.cumsum([0] + [w.rows for w in self.wheels])[:-1]

    @property
    def size(self) -> int:
        return sum(w.rows for w in self.wheels)

    def _roller_axis(self, i: int, jac: NDArray[np.float64]) -> NDArray[np.float64]:
        """u of Swedish wheel i in the world's ground plane, from its spin axis (its Jacobian's own column)."""
        axis = jac[3:, self.model.joints[self._ids[i]].idx_v]
        a = np.array([axis[0], axis[1]]) / np.hypot(axis[0], axis[1])
        f = np.array([-a[1], a[0]])  # z x a
        gamma = float(self.wheels[i].roller_angle)  # type: ignore[arg-type]
        return np.cos(gamma) * a + np.sin(gamma) * f

    def contact_rows(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """World x and y of every wheel's contact velocity, (2 n_wheels, nv), Swedish wheels included."""
        q = np.asarray(q, dtype=float)
        self._check(q)
        pin.computeJointJacobians(self.model, self.data, q)
        rows = np.empty((2 * len(self.wheels), self.nv))
        for i, (jid, skew_d) in enumerate(zip(self._ids, self._skews)):
            jac = pin.getJointJacobian(self.model, self.data, jid, pin.LOCAL_WORLD_ALIGNED)
            rows[2 * i : 2 * i + 2] = jac[:2] - skew_d[:2] @ jac[3:]
        return rows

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
        for i, (jid, skew_d, first) in enumerate(zip(self._ids, self._skews, self._first)):
            jac = pin.getJointJacobian(self.model, self.data, jid, pin.LOCAL_WORLD_ALIGNED)
            contact = jac[:2] - skew_d[:2] @ jac[3:]
            if self.wheels[i].roller_angle is None:
                rows[first : first + 2] = contact
            else:
                rows[first] = self._roller_axis(i, jac) @ contact
        return rows

    def drift(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        self._check(q, v)
        pin.forwardKinematics(self.model, self.data, q, v, np.zeros(self.nv))
        pin.computeJointJacobians(self.model, self.data, q)
        out = []
        for i, (jid, d) in enumerate(zip(self._ids, self._offsets)):
            acc = pin.getClassicalAcceleration(self.model, self.data, jid, pin.LOCAL_WORLD_ALIGNED)
            contact = (acc.linear + np.cross(acc.angular, d))[:2]
            if self.wheels[i].roller_angle is None:
                out.append(contact)
                continue
            jac = pin.getJointJacobian(self.model, self.data, jid, pin.LOCAL_WORLD_ALIGNED)
            u = self._roller_axis(i, jac)
            velocity = pin.getVelocity(self.model, self.data, jid, pin.LOCAL_WORLD_ALIGNED)
            v_contact = (velocity.linear + np.cross(velocity.angular, d))[:2]
            u_dot = velocity.angular[2] * np.array([-u[1], u[0]])  # omega_z z x u
            out.append(np.array([u @ contact + u_dot @ v_contact]))
        return np.concatenate(out)
