"""Constraints that are constant in the frame turning with a planar root's heading.

A planar root joint with world-frame coordinates (x, y, phi) and velocities
(x_dot, y_dot, phi_dot) carries a platform. Many Pfaffian constraints of such
a robot (rolling wheels, the paper's Eq. (11)) depend on q only through the
heading phi, and only by a rotation:

    A(q) = W(phi) A_h T(phi),

- T(phi): the root's world velocity (x_dot, y_dot) turned into the heading
  frame, R(phi)^T (x_dot, y_dot) = (forward, leftward) [m/s]; the identity on
  every other velocity. T is orthogonal.
- A_h: a constant matrix (k, nv), the constraint in heading-frame velocities.
- W(phi): R(phi) on each listed pair of rows (world x, world y of a contact
  velocity), the identity on the other rows. W is orthogonal.

Then everything Eq. (14) needs is a constant matrix times per-state
rotations: the null space is S(q) = T(phi)^T S_h with S_h = null(A_h), the
multipliers are lambda = W(phi) mu with A_h^T mu = T(phi) r, and
|A^T lambda - r| = |A_h^T mu - T r|. :func:`constraints.inverse`
uses this to solve all states with a few matrix products
(:func:`solve_in_heading_frame`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from constraints.errors import ConstraintError, ShapeError
from constraints.nullspace import orthogonal_complement
from constraints.projection import solve_projected

Arr = NDArray[np.float64]


class HeadingFrame:
    """A(q) = W(phi) A_h T(phi) (module docstring), with S_h and pinv(A_h^T) computed once.

    Args:
        x, y: velocity indices of the root's world-frame x_dot and y_dot [m/s].
        heading: configuration index of phi [rad].
        turn: velocity index of phi_dot [rad/s].
        matrix: A_h, (k, nv).
        row_pairs: first row of each (world x, world y) row pair that W rotates.
    """

    def __init__(self, x: int, y: int, heading: int, turn: int, matrix: Arr, row_pairs: Sequence[int] = ()) -> None:
        self.x, self.y, self.heading, self.turn = int(x), int(y), int(heading), int(turn)
        self.matrix = np.array(matrix, dtype=float)
        if self.matrix.ndim != 2:
            raise ShapeError(f"the heading-frame matrix must be 2-D (k, nv), got shape {self.matrix.shape}")
        k, nv = self.matrix.shape
        if len({self.x, self.y, self.turn}) != 3 or not all(0 <= i < nv for i in (self.x, self.y, self.turn)):
            raise ShapeError(
                f"root velocity indices x={self.x}, y={self.y}, turn={self.turn} must be distinct and below nv={nv}"
            )
        self.row_pairs = np.array(row_pairs, dtype=np.intp)
        if np.any(self.row_pairs < 0) or np.any(self.row_pairs + 1 >= k):
            raise ShapeError(f"row pairs {self.row_pairs.tolist()} do not fit in {k} rows")
        self.null_space = orthogonal_complement(self.matrix)
        self.multiplier_map = np.linalg.pinv(self.matrix.T)  # mu = pinv(A_h^T) r: least squares, minimum norm

    def cos_sin(self, qs: Arr) -> tuple[Arr, Arr]:
        """cos phi, sin phi of each configuration (N,)."""
        phi = qs[:, self.heading]
        return np.cos(phi), np.sin(phi)

    def to_heading(self, vs: Arr, c: Arr, s: Arr) -> Arr:
        """T(phi) v for stacked velocities or generalised forces (N, nv) (or (N, nv, m), along axis 1)."""
        out = np.array(vs, dtype=float)  # a copy (also of broadcast views)
        cc, ss = (c, s) if vs.ndim == 2 else (c[:, None], s[:, None])
        vx, vy = vs[:, self.x], vs[:, self.y]
        out[:, self.x] = cc * vx + ss * vy
        out[:, self.y] = cc * vy - ss * vx
        return out

    def from_heading(self, vs: Arr, c: Arr, s: Arr) -> Arr:
        """T(phi)^T v (the inverse rotation), same shapes as :meth:`to_heading`."""
        return self.to_heading(vs, c, -s)

    def rows_to_world(self, mu: Arr, c: Arr, s: Arr) -> Arr:
        """W(phi) mu for stacked row values (N, k) (or (N, k, ...)): each listed row pair turned by R(phi)."""
        out = mu.copy()
        if self.row_pairs.size:
            cc, ss = (c[:, None], s[:, None]) if mu.ndim == 2 else (c[:, None, None], s[:, None, None])
            mx, my = mu[:, self.row_pairs], mu[:, self.row_pairs + 1]
            out[:, self.row_pairs] = cc * mx - ss * my
            out[:, self.row_pairs + 1] = ss * mx + cc * my
        return out

    def matrices(self, qs: Arr) -> Arr:
        """A(q) = W A_h T for each configuration: (N, k, nv)."""
        c, s = self.cos_sin(qs)
        a_t = np.broadcast_to(self.matrix.T, (len(qs), *self.matrix.T.shape))
        a_t = self.from_heading(a_t, c, s)  # (A_h T)^T = T^T A_h^T
        return self.rows_to_world(np.swapaxes(a_t, 1, 2), c, s)

    def drifts(self, qs: Arr, vs: Arr) -> Arr:
        """(dA/dt) v for each state: (N, k).

        With R' = R J (J the quarter turn), dW/dt = phi_dot W J_rows and dT/dt = -phi_dot J T, so
        (dA/dt) v = phi_dot W (J_rows A_h T v - A_h J T v), J acting on the root's (x, y) only.
        """
        c, s = self.cos_sin(qs)
        z = self.to_heading(vs, c, s)
        rows = z @ self.matrix.T
        turned = np.zeros_like(rows)  # J_rows: a quarter turn of each row pair, zero on the other rows
        if self.row_pairs.size:
            turned[:, self.row_pairs], turned[:, self.row_pairs + 1] = (
                -rows[:, self.row_pairs + 1],
                rows[:, self.row_pairs],
            )
        jz = -np.outer(z[:, self.y], self.matrix[:, self.x]) + np.outer(z[:, self.x], self.matrix[:, self.y])
        return self.rows_to_world(vs[:, self.turn, None] * (turned - jz), c, s)

    def null_spaces(self, qs: Arr) -> Arr:
        """S(q) = T(phi)^T S_h: (N, nv, d), orthonormal columns."""
        c, s = self.cos_sin(qs)
        return self.from_heading(np.broadcast_to(self.null_space, (len(qs), *self.null_space.shape)), c, s)


def solve_in_heading_frame(
    frame: HeadingFrame, qs: Arr, vs: Arr, h: Arr, e: Arr | None, e_heading: Arr | None
) -> tuple[Arr, Arr, Arr, Arr]:
    """Eq. (14) for N states when A(q) = W A_h T (module docstring).

    Args:
        qs, vs: configurations (N, nq) and velocities (N, nv).
        h: M a + V, (N, nv).
        e: E(q), (N, nv, m), used when ``e_heading`` is None.
        e_heading: T(phi) E(q) when it is the same constant (nv, m) for every state: the
            projected system S_h^T T E tau = S_h^T T h is then factorised once.

    Returns:
        tau (N, m), lambda (N, k), fit residual |E tau - A^T lambda - h| (N,) and |A v| (N,), as
        :func:`constraints.solve_constrained` and :class:`constraints.InverseDynamics` define them.
    """
    c, s = frame.cos_sin(qs)
    s_h = frame.null_space
    h_h = frame.to_heading(h, c, s)
    tau: NDArray[np.floating]
    if e_heading is not None:
        p = s_h.T @ e_heading  # (d, m), one for all states
        try:
            inverse = np.linalg.inv(p) if p.shape[0] == p.shape[1] else np.linalg.pinv(p)
        except np.linalg.LinAlgError as exc:
            raise ConstraintError(
                "the actuators cannot move the robot along every free direction (S^T E is singular)"
            ) from exc
        tau = h_h @ (s_h @ inverse.T)  # tau = P^-1 S_h^T T h, one constant (nv, m) map
        r = tau @ e_heading.T
        r -= h_h  # T (E tau - h), (N, nv)
    else:
        if e is None:
            raise ShapeError("solve_in_heading_frame needs E(q) or a constant T E")
        e_h = frame.to_heading(e, c, s)  # (N, nv, m)
        p = np.swapaxes(e_h, 1, 2) @ s_h  # (N, m, d) = (S_h^T T E)^T
        p = np.swapaxes(p, 1, 2)
        b = h_h @ s_h  # S^T h = S_h^T T h, (N, d)
        tau = solve_projected(p, b)
        r = (e_h @ tau[..., None])[..., 0] - h_h
    mu = r @ frame.multiplier_map.T  # heading-frame multipliers, (N, k)
    misfit = mu @ frame.matrix
    fit = _norms(np.subtract(r, misfit, out=misfit))
    lam = frame.rows_to_world(mu, c, s)
    residual = _norms(frame.to_heading(vs, c, s) @ frame.matrix.T)
    return np.asarray(tau, dtype=float), lam, fit, residual


def _norms(x: Arr) -> Arr:
    """Euclidean norm of each row."""
    return np.sqrt(np.einsum("ij,ij->i", x, x))
