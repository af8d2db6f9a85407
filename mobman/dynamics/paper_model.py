"""Formulation (a): the paper's own coordinates, constraint and input matrix.

q = [x_F, y_F, phi, theta_1, ..., theta_n] (the reduced model's
coordinates), one constraint, Eq. (1)/(11):

    A(q) = [sin phi, -cos phi, l_G, 0, ..., 0],

and the input matrix E(q) of Eq. (14), which the paper does not print. It
follows from virtual work: wheel i pushes the platform along its heading
e(phi) = (cos phi, sin phi) with force tau_i / r at its contact point
P_i = F - l_G e(phi) +- (b/2) n(phi), n(phi) = (-sin phi, cos phi), the left
wheel on the + side. The generalised force is (dP_i/dq)^T (tau_i / r) e:

    E = [[ c/r,      c/r    , 0 ],
         [ s/r,      s/r    , 0 ],
         [-b/(2r),   b/(2r) , 0 ],
         [ 0,        0      , I ]]

(columns tau_l, tau_r, then the arm joints, whose torques act on their own
relative coordinates). The null space S(q) is the kinematic map of Eq. (2)
from [theta_l_dot, theta_r_dot, arm rates] to q_dot, with A S = 0.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from constraints import Actuation, HeadingFrame, PfaffianConstraint


class PaperConstraint(PfaffianConstraint):
    """A(q) of Eq. (11) [m/s per unit q_dot], with the null space of Eq. (2).

    A(q) q_dot = x_dot sin phi - y_dot cos phi + l_G phi_dot = -n(phi) . v_G is
    minus the sideways velocity of G, the axle midpoint, along
    n(phi) = (-sin phi, cos phi) (to the platform's left). With Eq. (14),
    M a + V = E tau - A^T lambda, the constraint force -A^T lambda is the
    generalised force of the force lambda n(phi) applied at G: lambda [N] is
    the ground's sideways push on the platform, positive towards its left
    (towards the centre of a left turn: driving G at speed u on a left turn
    of rate omega with the centre of mass on the heading line through G gives
    lambda = +m u omega).

    In heading-frame velocities (forward, leftward velocity of F, phi_dot) the
    row is the constant [0, -1, l_G, 0, ...] (:attr:`heading_frame`, used by
    :func:`constraints.inverse`). Everything is vectorised over
    stacks of states.
    """

    def __init__(self, r: float, b: float, l_g: float, n_arm: int, nq: int | None = None) -> None:
        """``n_arm`` joint velocities; ``nq`` the model's configuration size (3 + n_arm unless continuous
        joints store (cos, sin))."""
        self.r, self.b, self.l_g, self.n_arm = float(r), float(b), float(l_g), n_arm
        self.nv = 3 + n_arm
        self.nq = self.nv if nq is None else int(nq)
        row = np.zeros((1, self.nv))
        row[0, 1], row[0, 2] = -1.0, self.l_g
        self.heading_frame = HeadingFrame(0, 1, 2, 2, row)

    @property
    def size(self) -> int:
        return 1

    def matrices(self, qs: NDArray[np.float64]) -> NDArray[np.float64]:
        phi = np.asarray(qs, dtype=float)[:, 2]
        out = np.zeros((len(phi), 1, self.nv))
        out[:, 0, 0] = np.sin(phi)
        out[:, 0, 1] = -np.cos(phi)
        out[:, 0, 2] = self.l_g
        return out

    def matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.matrices(np.asarray(q, dtype=float)[None])[0]

    def drifts(self, qs: NDArray[np.float64], vs: NDArray[np.float64]) -> NDArray[np.float64]:
        """d/dt(A) v = phi_dot (x_dot cos phi + y_dot sin phi)."""
        phi, vs = np.asarray(qs, dtype=float)[:, 2], np.asarray(vs, dtype=float)
        return (vs[:, 2] * (vs[:, 0] * np.cos(phi) + vs[:, 1] * np.sin(phi)))[:, None]

    def drift(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.drifts(np.asarray(q, dtype=float)[None], np.asarray(v, dtype=float)[None])[0]

    def null_spaces(self, qs: NDArray[np.float64], matrices: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """S(q) of Eq. (2): q_dot = S(q) [theta_l_dot, theta_r_dot, arm rates]."""
        phi = np.asarray(qs, dtype=float)[:, 2]
        c, s = np.cos(phi), np.sin(phi)
        r, b, l_g, n = self.r, self.b, self.l_g, self.n_arm
        out = np.zeros((len(phi), 3 + n, 2 + n))
        out[:, 0, 0] = r / 2 * c + l_g * r / b * s
        out[:, 0, 1] = r / 2 * c - l_g * r / b * s
        out[:, 1, 0] = r / 2 * s - l_g * r / b * c
        out[:, 1, 1] = r / 2 * s + l_g * r / b * c
        out[:, 2, 0] = -r / b
        out[:, 2, 1] = r / b
        out[:, 3:, 2:] = np.eye(n)
        return out

    def null_space(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.null_spaces(np.asarray(q, dtype=float)[None])[0]


class PaperActuation(Actuation):
    """E(q) of Eq. (14), derived by virtual work (module docstring)."""

    def __init__(self, r: float, b: float, names: tuple[str, ...]) -> None:
        self.r, self.b = float(r), float(b)
        self.names = names
        self.nv = 1 + len(names)  # 3 platform coordinates + (len - 2) arm joints

    def matrices(self, qs: NDArray[np.float64]) -> NDArray[np.float64]:
        phi = np.asarray(qs, dtype=float)[:, 2]
        c, s = np.cos(phi), np.sin(phi)
        m = len(self.names)
        out = np.zeros((len(phi), self.nv, m))
        out[:, 0, 0] = out[:, 0, 1] = c / self.r
        out[:, 1, 0] = out[:, 1, 1] = s / self.r
        out[:, 2, 0] = -self.b / (2 * self.r)
        out[:, 2, 1] = self.b / (2 * self.r)
        out[:, 3:, 2:] = np.eye(m - 2)
        return out

    def heading_matrix(self, frame: HeadingFrame) -> NDArray[np.float64] | None:
        """T(phi) E(q): the wheel forces along the heading are (1/r, 0) in the heading frame, for every phi."""
        if (frame.x, frame.y, frame.heading) != (0, 1, 2):
            return None
        return self.matrices(np.zeros((1, self.nv)))[0]  # E at phi = 0, where T is the identity

    def matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.matrices(np.asarray(q, dtype=float)[None])[0]
