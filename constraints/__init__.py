"""Pfaffian constraints A(q) v = 0 over any Pinocchio model.

This package knows nothing of mobile manipulators: it takes a Pinocchio
model, a constraint (A(q) and its drift) and an actuation map E(q), and
solves Eq. (14) of the paper for the efforts and the Lagrange multipliers by
orthogonal complements.

The public names are imported when first used (PEP 562), so that importing
``constraints.errors`` (as mobman's command line does to catch its errors)
does not load Pinocchio.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "Actuation": "constraints.actuation",
    "ConstraintError": "constraints.errors",
    "CoupledActuation": "constraints.actuation",
    "ForwardDynamics": "constraints.forward_dynamics",
    "HeadingFrame": "constraints.heading",
    "InverseDynamics": "constraints.inverse",
    "JointActuation": "constraints.actuation",
    "ModelError": "constraints.errors",
    "Mobility": "constraints.mobility",
    "PfaffianConstraint": "constraints.pfaffian",
    "PlanarRollingConstraint": "constraints.planar_wheels",
    "RANK_RTOL": "constraints.nullspace",
    "ReducedAcceleration": "constraints.forward_dynamics",
    "RollingWheelConstraint": "constraints.wheels",
    "ShapeError": "constraints.errors",
    "StackedConstraint": "constraints.pfaffian",
    "Wheel": "constraints.wheels",
    "WheelGeometry": "constraints.planar_wheels",
    "base_mobility": "constraints.mobility",
    "batched_rnea": "constraints.inverse",
    "coupled_basis": "constraints.actuation",
    "inverse_dynamics": "constraints.inverse",
    "kkt_forward_dynamics": "constraints.forward_dynamics",
    "matrix_rank": "constraints.nullspace",
    "orthogonal_complement": "constraints.nullspace",
    "orthogonal_complements": "constraints.nullspace",
    "partitioned_basis": "constraints.forward_dynamics",
    "planar_root_joint": "constraints.planar_wheels",
    "rank_threshold": "constraints.nullspace",
    "reduced_forward_dynamics": "constraints.forward_dynamics",
    "require_mobility": "constraints.mobility",
    "solve_constrained": "constraints.inverse",
    "solve_in_heading_frame": "constraints.heading",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'constraints' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])


if TYPE_CHECKING:
    from constraints.actuation import Actuation, CoupledActuation, JointActuation, coupled_basis
    from constraints.errors import ConstraintError, ModelError, ShapeError
    from constraints.forward_dynamics import (
        ForwardDynamics,
        ReducedAcceleration,
        kkt_forward_dynamics,
        partitioned_basis,
        reduced_forward_dynamics,
    )
    from constraints.heading import HeadingFrame, solve_in_heading_frame
    from constraints.inverse import InverseDynamics, batched_rnea, inverse_dynamics, solve_constrained
    from constraints.mobility import Mobility, base_mobility, require_mobility
    from constraints.nullspace import (
        RANK_RTOL,
        matrix_rank,
        orthogonal_complement,
        orthogonal_complements,
        rank_threshold,
    )
    from constraints.pfaffian import PfaffianConstraint, StackedConstraint
    from constraints.planar_wheels import PlanarRollingConstraint, WheelGeometry, planar_root_joint
    from constraints.wheels import RollingWheelConstraint, Wheel
