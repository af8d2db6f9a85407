"""Orthogonal complements of constraint matrices.

For a Pfaffian constraint A(q) v = 0 with A of shape (k, nv), the feasible
velocities are v = S(q) nu, where the columns of S span the null space of A
(A S = 0). The paper obtains the equations of motion by such orthogonal
complements; here S is computed by a singular value decomposition, which is
robust to redundant (rank-deficient) rows: two wheels on one axle give the
same sideways row, and A then has rank k - 1.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from constraints.errors import ShapeError

RANK_RTOL = 1e-10
"""Rank tolerance: singular values at or below RANK_RTOL * max(s_max, 1) count as zero.

Relative to the largest singular value s_max when s_max >= 1, absolute
(RANK_RTOL itself) below: a matrix made only of rounding noise has rank 0
instead of full rank.
"""


def rank_threshold(s_max: ArrayLike, rtol: float = RANK_RTOL) -> NDArray[np.float64]:
    """The singular value at or below which a direction counts as null: rtol * max(s_max, 1) (:data:`RANK_RTOL`)."""
    return rtol * np.maximum(np.asarray(s_max, dtype=float), 1.0)


def matrix_rank(a: ArrayLike, rtol: float = RANK_RTOL) -> int:
    """Numerical rank of ``a`` (k, n): singular values above :func:`rank_threshold` count."""
    a = np.asarray(a, dtype=float)
    if a.size == 0:
        return 0
    s = np.linalg.svd(a, compute_uv=False)
    return int(np.count_nonzero(s > rank_threshold(s[0], rtol)))


def orthogonal_complement(a: ArrayLike, rtol: float = RANK_RTOL) -> NDArray[np.float64]:
    """An orthonormal basis S (n, n - rank) of the null space of ``a`` (k, n).

    ``a`` may have redundant rows; its rank is decided by :func:`rank_threshold`
    (relative to the largest singular value, absolute below 1). ``a`` with no
    rows gives the identity.
    """
    a = np.asarray(a, dtype=float)
    if a.ndim != 2:
        raise ShapeError(f"constraint matrix must be 2-D (k, nv), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ShapeError("constraint matrix holds NaN or infinite values")
    n = a.shape[1]
    if a.shape[0] == 0:
        return np.eye(n)
    _, s, vt = np.linalg.svd(a, full_matrices=True)
    rank = int(np.count_nonzero(s > rank_threshold(s[0], rtol)))
    return vt[rank:].T.copy()


def orthogonal_complements(a: NDArray[np.float64], rtol: float = RANK_RTOL) -> NDArray[np.float64]:
    """:func:`orthogonal_complement` of each matrix of a stack (N, k, n): shape (N, n, n - rank).

    The rank must be the same for every matrix of the stack.
    """
    a = np.asarray(a, dtype=float)
    if a.ndim != 3:
        raise ShapeError(f"constraint matrices must be stacked as (N, k, nv), got shape {a.shape}")
    n_states, k, n = a.shape
    if k == 0 or n_states == 0:
        return np.broadcast_to(np.eye(n), (n_states, n, n)).copy()
    if not np.all(np.isfinite(a)):
        raise ShapeError("constraint matrices hold NaN or infinite values")
    _, s, vt = np.linalg.svd(a, full_matrices=True)
    ranks = np.count_nonzero(s > rank_threshold(s[:, :1], rtol), axis=1)
    if np.any(ranks != ranks[0]):
        raise ShapeError(f"constraint rank changes along the states: ranks {sorted(set(ranks.tolist()))}")
    return np.swapaxes(vt[:, ranks[0] :, :], 1, 2).copy()
