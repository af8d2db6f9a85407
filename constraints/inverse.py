"""Inverse dynamics on the constraint manifold, Eq. (14) of the paper.

    M(q) a + V(q, v) = E(q) tau - A(q)^T lambda

Given the motion (q, v, a), h = M a + V comes from Pinocchio's RNEA. The
actuator efforts follow from the orthogonal complement S (A S = 0): the
constraint forces A^T lambda do no work along S, so

    S^T E tau = S^T h.                                   (projected Eq. (14))

When S^T E is square (as many actuators as free motions) tau is unique.
Otherwise tau is its least-squares solution (fewer actuators: the fit
residual says how far the motion is from being producible) or the
minimum-norm one (redundant actuators). The multipliers then solve
A^T lambda = E tau - h: exactly when A has full row rank, and as the
minimum-norm least-squares solution when rows are redundant (two wheels on
one axle share the sideways row, so only the sum of their sideways forces is
determined). The returned fit residual |E tau - A^T lambda - h| is zero
(to rounding) whenever Eq. (14) has an exact solution.

Sign of lambda: -A(q)^T lambda is the generalised constraint force, so a
row whose A(q) v is the velocity of a point along a direction (a wheel's
world x or y contact velocity) has -lambda as the force the constraint
exerts on the robot at that point along that direction.

M a + V comes from Pinocchio's batched RNEA (``pin.rneaInParallel`` over a
``pin.ModelPool``, one thread) when this Pinocchio has it, else from a loop
of ``pin.rnea``. A constraint with a heading frame (:mod:`constraints.heading`)
is solved for all states with constant matrices; any other constraint with
stacked per-state matrices and null spaces (:func:`solve_constrained`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints.actuation import Actuation
from constraints.errors import ShapeError
from constraints.heading import solve_in_heading_frame
from constraints.pfaffian import PfaffianConstraint
from constraints.projection import solve_projected


@dataclass(frozen=True)
class InverseDynamics:
    """Efforts and multipliers for N states.

    Attributes:
        tau: actuator efforts, (N, m) [N m or N, per actuator].
        lam: Lagrange multipliers, (N, k) [N for rows in m/s]: -A^T lambda is the
            generalised constraint force (module docstring for the sign).
        fit_residual: |E tau - A^T lambda - (M a + V)| per state, (N,).
        constraint_residual: |A(q) v| per state, (N,): zero on a feasible motion.
    """

    tau: NDArray[np.float64]
    lam: NDArray[np.float64]
    fit_residual: NDArray[np.float64]
    constraint_residual: NDArray[np.float64]


def solve_constrained(
    h: NDArray[np.float64],
    e: NDArray[np.float64],
    a: NDArray[np.float64],
    s: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Solve E tau - A^T lambda = h for stacks of states.

    Args:
        h: M a + V, (N, nv).
        e: E(q), (N, nv, m).
        a: A(q), (N, k, nv).
        s: null-space bases, (N, nv, d) with A S = 0 (any basis).

    Returns:
        tau (N, m), lambda (N, k) and the fit residual (N,).
    """
    n, nv = h.shape
    if e.shape[:2] != (n, nv) or a.shape[0] != n or a.shape[2] != nv or s.shape[:2] != (n, nv):
        raise ShapeError(f"inconsistent shapes: h {h.shape}, E {e.shape}, A {a.shape}, S {s.shape}")
    st = np.swapaxes(s, 1, 2)
    p = st @ e  # (N, d, m)
    b = (st @ h[..., None])[..., 0]  # (N, d)
    d, m = p.shape[1:]
    tau = solve_projected(p, b)
    r = (e @ tau[..., None])[..., 0] - h  # = A^T lambda
    k = a.shape[1]
    if k == 0:
        lam: NDArray[np.float64] = np.zeros((n, 0))
    elif nv - d == k:  # full row rank: normal equations are exact and cheap
        aat = a @ np.swapaxes(a, 1, 2)
        ar = (a @ r[..., None])[..., 0]
        lam = np.asarray(ar / aat[:, 0, :] if k == 1 else np.linalg.solve(aat, ar[..., None])[..., 0], dtype=float)
    else:
        lam = (np.linalg.pinv(np.swapaxes(a, 1, 2)) @ r[..., None])[..., 0]
    fit = np.linalg.norm(r - (np.swapaxes(a, 1, 2) @ lam[..., None])[..., 0], axis=1)
    return np.asarray(tau, dtype=float), np.asarray(lam, dtype=float), np.asarray(fit, dtype=float)


POOL_MIN_STATES = 32
"""Fewer states than this run as a ``pin.rnea`` loop: building a ``pin.ModelPool`` costs about 20 RNEA calls."""


def batched_rnea(
    model: pin.Model,
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    data: pin.Data | None = None,
    pool: pin.ModelPool | None = None,
) -> NDArray[np.float64]:
    """M(q) a + V(q, v) for states stacked by row (N, nq), (N, nv), (N, nv): shape (N, nv).

    Pinocchio's ``rneaInParallel`` on one thread where this Pinocchio has it (4.1 does)
    for :data:`POOL_MIN_STATES` states or more (over ``pool`` when given, a ``pin.ModelPool(model, 1)``),
    a ``pin.rnea`` loop (reusing ``data``) otherwise.
    """
    n = q.shape[0]
    if n >= POOL_MIN_STATES and hasattr(pin, "rneaInParallel"):
        out = np.empty((model.nv, n), order="F")  # out.T is (N, nv), C-ordered
        pool = pin.ModelPool(model, 1) if pool is None else pool
        # (N, nq) C-ordered arrays are (nq, N) Fortran-ordered ones once transposed: no copy.
        pin.rneaInParallel(1, pool, q.T, v.T, a.T, out)
        return out.T
    data = model.createData() if data is None else data
    h = np.empty((n, model.nv))
    for i in range(n):
        h[i] = pin.rnea(model, data, q[i], v[i], a[i])
    return h


def inverse_dynamics(
    model: pin.Model,
    constraint: PfaffianConstraint,
    actuation: Actuation,
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    data: pin.Data | None = None,
) -> InverseDynamics:
    """Efforts and multipliers of Eq. (14) for states stacked by row.

    Args:
        model: the Pinocchio model (its gravity is included in V).
        constraint: A(q) over the model's velocities.
        actuation: E(q).
        q: configurations (N, nq); v: velocities (N, nv); a: accelerations (N, nv).
        data: a Pinocchio data to reuse when the RNEA runs as a loop.
    """
    q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
    n = q.shape[0]
    for name, x, width in (("q", q, model.nq), ("v", v, model.nv), ("a", a, model.nv)):
        if x.shape != (n, width):
            raise ShapeError(f"{name} must have shape ({n}, {width}), got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ShapeError(f"{name} holds NaN or infinite values")
    if (constraint.nq, constraint.nv) != (model.nq, model.nv) or actuation.nv != model.nv:
        raise ShapeError(
            f"constraint (nq={constraint.nq}, nv={constraint.nv}) and actuation (nv={actuation.nv}) "
            f"do not fit the model (nq={model.nq}, nv={model.nv})"
        )
    if n <= BLOCK_STATES:
        return _solve(model, constraint, actuation, q, v, a, data, None)
    pool = pin.ModelPool(model, 1) if hasattr(pin, "rneaInParallel") else None
    blocks = [
        _solve(model, constraint, actuation, q[i : i + BLOCK_STATES], v[i : i + BLOCK_STATES],
               a[i : i + BLOCK_STATES], data, pool)
        for i in range(0, n, BLOCK_STATES)
    ]  # fmt: skip
    return InverseDynamics(*(np.concatenate([getattr(b, f.name) for b in blocks]) for f in fields(InverseDynamics)))


BLOCK_STATES = 2048
"""States solved together by :func:`inverse_dynamics`: a longer motion is solved block by block, so that each
block's temporaries (the RNEA's output, the solve's products: a few (2048, nv) arrays) are small and the allocator
hands the same memory to the next block, instead of mapping fresh pages for every array of every state at once
(one page fault per 4 KiB, 2-3 us each on a virtual machine: about 1,000 faults, a sixth of the RNEA's time, for
4,001 TIAGo states solved at once)."""


def _solve(model: pin.Model, constraint: PfaffianConstraint, actuation: Actuation, q: NDArray[np.float64],
           v: NDArray[np.float64], a: NDArray[np.float64], data: pin.Data | None, pool: pin.ModelPool | None,
           ) -> InverseDynamics:  # fmt: skip
    """:func:`inverse_dynamics` for checked states, all at once."""
    h = batched_rnea(model, q, v, a, data, pool)
    frame = constraint.heading_frame
    if frame is not None:
        e_heading = actuation.heading_matrix(frame)
        e = actuation.matrices(q) if e_heading is None else None
        tau, lam, fit, residual = solve_in_heading_frame(frame, q, v, h, e, e_heading)
        return InverseDynamics(tau=tau, lam=lam, fit_residual=fit, constraint_residual=residual)
    mats = constraint.matrices(q)
    tau, lam, fit = solve_constrained(h, actuation.matrices(q), mats, constraint.null_spaces(q, mats))
    residual = np.linalg.norm((mats @ v[..., None])[..., 0], axis=1)
    return InverseDynamics(tau=tau, lam=lam, fit_residual=fit, constraint_residual=residual)
