"""The projected Eq. (14), S^T E tau = S^T h, solved for stacks of states (shared by both solvers)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from constraints.errors import ConstraintError


def solve_projected(p: NDArray[np.floating], b: NDArray[np.floating]) -> NDArray[np.floating]:
    """tau of the projected Eq. (14), S^T E tau = S^T h, for stacks: p = S^T E (N, d, m), b = S^T h (N, d).

    Exact when p is square (as many actuators as free motions), else least squares (fewer
    actuators) or minimum norm (more).
    """
    if p.shape[1] == p.shape[2]:
        try:
            return np.linalg.solve(p, b[..., None])[..., 0]
        except np.linalg.LinAlgError as exc:
            raise ConstraintError(
                "the actuators cannot move the robot along every free direction (S^T E is singular)"
            ) from exc
    return (np.linalg.pinv(p) @ b[..., None])[..., 0]
