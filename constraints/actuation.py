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
