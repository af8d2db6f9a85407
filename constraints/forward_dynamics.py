"""Constrained forward dynamics: accelerations and multipliers from applied efforts.

With M(q) a + V(q, v) = Q - A(q)^T lambda (Q = E tau, the generalised
forces of the actuators) and the acceleration-level constraint
A a + drift(q, v) = 0, two equivalent forms:

- KKT: [M A^T; A 0] [a; lambda] = [Q - V; -drift]. Redundant rows (two
  wheels on one axle) make the matrix singular; it is then solved in the
  least-squares sense, which gives the unique a and the minimum-norm lambda.
- Reduced (null space): a = S w + a_p, with A S = 0 and a_p any
  solution of A a_p = -drift (here the minimum-norm one, -A^+ drift), so

      S^T M S w = S^T (Q - V - M a_p).

  This is S^T M S nu_dot + S^T (M S_dot nu + V) = S^T Q written without
  S_dot: A S_dot nu = -drift along the motion, so S_dot nu and a_p differ by
  a null-space direction, which the projection absorbs into w. So w is not
  d nu/dt (v = S nu): w = nu_dot + S^+ (S_dot nu - a_p), equal to nu_dot only
  when S_dot nu = a_p (e.g. S constant and no drift).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints.errors import ConstraintError
from constraints.pfaffian import PfaffianConstraint

Arr = NDArray[np.float64]


@dataclass(frozen=True)
class ForwardDynamics:
    """a (nv,) [unit/s^2] and lambda (k,) for one state."""

    a: Arr
    lam: Arr


@dataclass(frozen=True)
class ReducedAcceleration:
    """The reduced solve's a = S w + a_p (module docstring); unpacks as ``w, a``.

    Attributes:
        null_space_part: w (d,), coordinates along S's columns of a - a_p; not d nu/dt.
        a: the full acceleration (nv,) [unit/s^2], the same as the KKT form's.
    """

    null_space_part: Arr
    a: Arr

    def __iter__(self) -> Iterator[Arr]:
        return iter((self.null_space_part, self.a))


def _mass(model: pin.Model, data: pin.Data, q: Arr) -> Arr:
    m = pin.crba(model, data, q)
    return np.triu(m) + np.triu(m, 1).T


def kkt_forward_dynamics(
    model: pin.Model, data: pin.Data, constraint: PfaffianConstraint, q: Arr, v: Arr, generalised_force: Arr
) -> ForwardDynamics:
    """Accelerations and multipliers from the KKT system (least squares when rows are redundant)."""
    m = _mass(model, data, q)
    bias = pin.rnea(model, data, q, v, np.zeros(model.nv))  # V(q, v), gravity included
    a_mat = constraint.matrix(q)
    k = a_mat.shape[0]
    kkt = np.block([[m, a_mat.T], [a_mat, np.zeros((k, k))]])
    rhs = np.concatenate([generalised_force - bias, -constraint.drift(q, v)])
    sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    return ForwardDynamics(a=sol[: model.nv], lam=sol[model.nv :])


def reduced_forward_dynamics(
    model: pin.Model,
    data: pin.Data,
    constraint: PfaffianConstraint,
    basis: Arr,
    q: Arr,
    v: Arr,
    generalised_force: Arr,
) -> ReducedAcceleration:
    """The full acceleration a = S w + a_p and its null-space part w (not d nu/dt; module docstring).

    (When S holds an identity on some velocities, their rates are the
    corresponding entries of a, not of w: a_p may move them too.)

    Args:
        basis: S(q), (nv, d) with A(q) S = 0 (any basis; its columns define nu).
        v: the velocity, S nu.
    """
    m = _mass(model, data, q)
    bias = pin.rnea(model, data, q, v, np.zeros(model.nv))
    a_mat = constraint.matrix(q)
    a_p = -np.linalg.pinv(a_mat) @ constraint.drift(q, v) if a_mat.size else np.zeros(model.nv)
    reduced_mass = basis.T @ m @ basis
    try:
        w = np.linalg.solve(reduced_mass, basis.T @ (generalised_force - bias - m @ a_p))
    except np.linalg.LinAlgError as exc:
        raise ConstraintError("the reduced mass matrix S^T M S is singular: some free motion has no inertia") from exc
    return ReducedAcceleration(null_space_part=w, a=basis @ w + a_p)


def partitioned_basis(a_mat: Arr, independent: NDArray[np.intp]) -> Arr:
    """S = [-A_dep^+ A_ind; I] (rows in the model's order): nu are the velocities at ``independent``.

    Smooth in q wherever A_dep (the columns of the other velocities) keeps
    full column rank, which an orthonormal SVD basis is not; raises
    :class:`ConstraintError` otherwise.
    """
    nv = a_mat.shape[1]
    dependent = np.setdiff1d(np.arange(nv), independent)
    a_dep, a_ind = a_mat[:, dependent], a_mat[:, independent]
    s = np.zeros((nv, len(independent)))
    s[independent] = np.eye(len(independent))
    if dependent.size:
        if np.linalg.matrix_rank(a_dep) < dependent.size:
            raise ConstraintError(
                f"the constraint does not determine the velocities {dependent.tolist()} from the others "
                "(singular partition): choose other independent velocities"
            )
        s[dependent] = -np.linalg.pinv(a_dep) @ a_ind
    error = float(np.max(np.abs(a_mat @ s), initial=0.0))
    if not error <= 1e-9 * max(1.0, float(np.max(np.abs(a_mat)))):
        raise ConstraintError(
            f"the actuated velocities do not move the robot within its rolling constraint here (it is violated by "
            f"{error:.3g} per unit rate): the configuration is singular, or its values too large to compute with"
        )
    return s
