"""What a set of wheels lets a base do: Campion's degrees of mobility and steerability.

Campion, Bastin and d'Andrea-Novel (1996) classify a wheeled base by two
numbers at a configuration q:

- the degree of mobility delta_m: the dimension of the platform twists
  (x_dot, y_dot, phi_dot) that the wheels allow when every wheel spin,
  steering and swivel rate is free. Here it is the rank of the root's rows of
  the null-space basis S(q) of the base's A(q) (A S = 0): 2 for a
  differential drive, 1 for a car, 3 for mecanum wheels or casters.
- the degree of steerability delta_s: how many independent directions of
  that set the steered (centred) standard wheels can turn to: the rank of
  their sideways rows over the platform twist (a car 1, a base on two steered
  wheels 2).

A set of fixed wheels whose axles do not meet in one point cannot all roll:
delta_m = 0, the base cannot move without slipping, and
:func:`require_mobility` refuses it. A skid-steered base (four fixed
wheels on two axles) has delta_m = 1: it can only drive straight without
slipping, which is why it turns by sliding and needs a friction model
rather than these constraints.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints.errors import ModelError
from constraints.nullspace import matrix_rank, orthogonal_complement
from constraints.wheels import RollingWheelConstraint


@dataclass(frozen=True)
class Mobility:
    """Campion's degrees of a base at one configuration (module docstring).

    Attributes:
        mobility: delta_m, the dimension of the platform twists the wheels allow.
        steerability: delta_s, the independent steering directions of the steered standard wheels.
    """

    mobility: int
    steerability: int

    @property
    def maneuverability(self) -> int:
        """delta_m + delta_s: the platform freedoms reachable by moving and steering."""
        return self.mobility + self.steerability

    @property
    def campion_type(self) -> tuple[int, int]:
        """(delta_m, delta_s): (2, 0) differential drive, (1, 1) car, (3, 0) omnidirectional, ..."""
        return self.mobility, self.steerability


def base_mobility(
    constraint: RollingWheelConstraint, q: NDArray[np.float64], root_v: Sequence[int], steered: Sequence[int] = ()
) -> Mobility:
    """Campion's degrees of the base whose wheels make ``constraint``, at configuration ``q``.

    Args:
        constraint: the base's rolling rows (every wheel, standard and Swedish).
        q: the configuration (steering and swivel angles included).
        root_v: the velocity indices of the platform's (x_dot, y_dot, phi_dot).
        steered: indices (into ``constraint.wheels``) of the centred steered standard wheels.
    """
    root = list(root_v)
    s = orthogonal_complement(constraint.matrix(q))
    mobility = matrix_rank(s[root, :]) if s.size else 0
    if not steered:
        return Mobility(mobility, 0)
    contact = constraint.contact_rows(q)
    model, data = constraint.model, constraint.data
    pin.computeJointJacobians(model, data, np.asarray(q, dtype=float))
    sideways = []
    for i in steered:
        wheel = constraint.wheels[i]
        if wheel.roller_angle is not None:
            raise ModelError(f"wheel {wheel.joint!r} is a Swedish wheel; only standard wheels are steered here")
        jid = model.getJointId(wheel.joint)
        axis = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)[3:5, model.joints[jid].idx_v]
        axis = axis / np.hypot(axis[0], axis[1])
        sideways.append(axis @ contact[2 * i : 2 * i + 2][:, root])
    return Mobility(mobility, matrix_rank(np.array(sideways)))


def require_mobility(mobility: Mobility, wheels: Sequence[str]) -> None:
    """A :class:`ModelError` when the wheels leave the platform no motion without slipping (delta_m = 0)."""
    if mobility.mobility == 0:
        raise ModelError(
            f"the wheels {', '.join(wheels)} cannot all roll: no platform motion keeps every one of them from "
            "slipping (degree of mobility 0; fixed wheels whose axles do not meet in one point)"
        )
