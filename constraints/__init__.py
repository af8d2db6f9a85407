"""Pfaffian constraints A(q) v = 0 over any Pinocchio model.

This package knows nothing of mobile manipulators: it takes a Pinocchio
model, a constraint (A(q) and its drift) and an actuation map E(q), and
solves Eq. (14) of the paper for the efforts and the Lagrange multipliers by
orthogonal complements.
"""

from constraints.actuation import Actuation, JointActuation
from constraints.errors import ConstraintError, ModelError, ShapeError
from constraints.forward_dynamics import (
    ForwardDynamics,
    ReducedAcceleration,
    kkt_forward_dynamics,
    partitioned_basis,
    reduced_forward_dynamics,
)
from constraints.heading import HeadingFrame, solve_in_heading_frame
from constraints.inverse_dynamics import InverseDynamics, batched_rnea, inverse_dynamics, solve_constrained
from constraints.nullspace import RANK_RTOL, matrix_rank, orthogonal_complement, orthogonal_complements, rank_threshold
from constraints.pfaffian import PfaffianConstraint, StackedConstraint
from constraints.planar_wheels import PlanarRollingConstraint, WheelGeometry
from constraints.wheels import RollingWheelConstraint, Wheel

__all__ = [
    "RANK_RTOL",
    "Actuation",
    "ConstraintError",
    "ForwardDynamics",
    "HeadingFrame",
    "InverseDynamics",
    "JointActuation",
    "ModelError",
    "PfaffianConstraint",
    "PlanarRollingConstraint",
    "ReducedAcceleration",
    "RollingWheelConstraint",
    "ShapeError",
    "StackedConstraint",
    "Wheel",
    "WheelGeometry",
    "batched_rnea",
    "inverse_dynamics",
    "kkt_forward_dynamics",
    "matrix_rank",
    "orthogonal_complement",
    "orthogonal_complements",
    "partitioned_basis",
    "rank_threshold",
    "reduced_forward_dynamics",
    "solve_constrained",
    "solve_in_heading_frame",
]
