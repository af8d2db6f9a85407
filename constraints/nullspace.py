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
"""Singular values below RANK_RTOL times the largest one count as zero."""


def matrix_rank(a: ArrayLike, rtol: float = RANK_RTOL) -> int:
    """Numerical rank of ``a`` (k, n), with the tolerance of :data:`RANK_RTOL`."""
    a = np.asarray(a, dtype=float)
    if a.size == 0:
        return 0
    s = np.linalg.svd(a, compute_uv=False)
    return int(np.count_nonzero(s > rtol * max(s[0], 1.0)))


def orthogonal_complement(a: ArrayLike, rtol: float = RANK_RTOL) -> NDArray[np.float64]:
    """An orthonormal basis S (n, n - rank) of the null space of ``a`` (k, n).

    ``a`` may have redundant rows; its rank is decided with singular values
    relative to the largest (``rtol``). ``a`` with no rows gives the identity.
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
    rank = int(np.count_nonzero(s > rtol * max(s[0], 1.0)))
    return vt[rank:].T.copy()
