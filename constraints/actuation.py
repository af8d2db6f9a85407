"""Actuation maps E(q): generalised forces E(q) tau from actuator efforts."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints.errors import ModelError
from constraints.heading import HeadingFrame


class Actuation(ABC):
    """E(q) of shape (nv, m) and the actuators' names."""

    nv: int
    names: tuple[str, ...]

    @abstractmethod
    def matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """E(q), shape (nv, m)."""

    def matrices(self, qs: NDArray[np.float64]) -> NDArray[np.float64]:
        """E(q) for each row of ``qs``: shape (N, nv, m)."""
        if not len(qs):
            return np.empty((0, self.nv, len(self.names)))
        return np.stack([self.matrix(q) for q in qs])

    def heading_matrix(self, frame: HeadingFrame) -> NDArray[np.float64] | None:
        """T(phi) E(q) (:mod:`constraints.heading`) when it is one constant (nv, m) for all q, else None."""
        return None


class JointActuation(Actuation):
    """One actuator per named 1-DoF joint, its effort acting on that joint's velocity.

    E is constant: column i selects the velocity index of joint i. A positive
    effort acts along the joint's positive axis.
    """

    def __init__(self, model: pin.Model, joints: Sequence[str]) -> None:
        self.nv = model.nv
        self.names = tuple(joints)
        self._e = np.zeros((model.nv, len(joints)))
        for col, name in enumerate(joints):
            if not model.existJointName(name):
                raise ModelError(f"actuated joint {name!r} is not in the model")
            joint = model.joints[model.getJointId(name)]
            if joint.nv != 1:
                raise ModelError(f"actuated joint {name!r} has {joint.nv} velocities; only 1-DoF joints are actuated")
            self._e[joint.idx_v, col] = 1.0

    def matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._e.copy()

    def matrices(self, qs: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.broadcast_to(self._e, (len(qs), *self._e.shape))

    def heading_matrix(self, frame: HeadingFrame) -> NDArray[np.float64] | None:
        """E itself when no actuator acts on the root's x or y (T leaves E unchanged), else None."""
        return None if np.any(self._e[[frame.x, frame.y]]) else self._e.copy()


class CoupledActuation(Actuation):
    """Actuators that drive several 1-DoF joints through a constant linear transmission.

    The joints' velocities follow the actuators': v_joints = C v_actuators, with C
    (n_joints, m) constant (a ``<mimic>`` follower: its row is the multiplier in
    its leader's column; an uncoupled joint: a row of the identity). By virtual
    work (tau_act . v_act = tau_joints . v_joints for every v_act) the actuators'
    efforts are

        tau_act = C^T tau_joints,                                        (T1)

    where tau_joints are the efforts each joint would need if it had its own
    motor: a leader's effort is its own plus each follower's times its
    multiplier. :meth:`efforts` applies (T1) to inverse-dynamics results solved
    with one actuator per joint (:attr:`joint_actuation`).

    ``matrix`` is the generalised force of unit actuator efforts, E = E_j P with
    P = C (C^T C)^-1 (so that C^T P = I): it is valid on the coupled motion only,
    where the transmission's internal forces are those of the constraint
    v_joints = C v_act (use it with a null-space basis S C, S the basis over the
    joints' velocities, as :func:`coupled_basis` gives).
    """

    def __init__(self, model: pin.Model, joints: Sequence[str], names: Sequence[str], coupling: NDArray[np.float64]):
        self.joint_actuation = JointActuation(model, joints)
        self.nv = model.nv
        self.names = tuple(names)
        self.coupling = np.array(coupling, dtype=float)
        if self.coupling.shape != (len(joints), len(self.names)):
            raise ModelError(f"coupling must be ({len(joints)}, {len(self.names)}), got {self.coupling.shape}")
        if np.linalg.matrix_rank(self.coupling) < len(self.names):
            raise ModelError("the coupling's columns are dependent: two actuators would drive the same motion")
        split = self.coupling @ np.linalg.inv(self.coupling.T @ self.coupling)
        self._e = self.joint_actuation.matrix(np.zeros(model.nq)) @ split

    def matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._e.copy()

    def matrices(self, qs: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.broadcast_to(self._e, (len(qs), *self._e.shape))

    def efforts(self, joint_efforts: NDArray[np.float64]) -> NDArray[np.float64]:
        """(T1): actuator efforts (N, m) from per-joint efforts (N, n_joints)."""
        return np.asarray(joint_efforts, dtype=float) @ self.coupling

    def joint_velocities(self, velocities: NDArray[np.float64]) -> NDArray[np.float64]:
        """v_joints = C v_act for rows of actuator velocities (N, m): shape (N, n_joints)."""
        return np.asarray(velocities, dtype=float) @ self.coupling.T


def coupled_basis(joint_basis: NDArray[np.float64], coupling: NDArray[np.float64]) -> NDArray[np.float64]:
    """S C: a null-space basis whose columns move the actuators (``joint_basis``: (nv, n_joints) over the joints)."""
    return np.asarray(joint_basis, dtype=float) @ np.asarray(coupling, dtype=float)
