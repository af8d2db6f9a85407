"""An independent symbolic derivation of the paper's Eq. (12)-(14) (sympy).

Nothing here uses mobman or Pinocchio: positions of G, A, B from the
paper's geometry (NOTES.md), the Lagrangian of Eq. (12), Lagrange's
equations for M(q) and V(q, q_dot), E(q) from virtual work, and A(q) of
Eq. (11).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from mobman.robot.paper_parameters import PAPER


@cache
def derive(payload_mass: float = 0.0) -> dict[str, object]:
    """Lambdified M, V, E, A and T; ``payload_mass`` [kg] adds a point mass at the end of link 2 (l_2 from joint 2)."""
    x, y, phi, t1, t2 = q = sp.symbols("x y phi theta1 theta2")
    qd = sp.symbols("xd yd phid theta1d theta2d")
    p = PAPER
    l_g, l1, l2, l11, l22 = (sp.nsimplify(v) for v in (p.l_G, p.l_1, p.l_2, p.l_11, p.l_22))
    m_p = sp.nsimplify(payload_mass)
    r, b = sp.nsimplify(p.r), sp.nsimplify(p.b)
    m0, m1, m2 = (sp.nsimplify(v) for v in (p.m_0, p.m_1, p.m_2))
    j0, j1, j2 = (sp.nsimplify(v) for v in (p.J_0, p.J_1, p.J_2))

    def e(a: sp.Expr) -> sp.Matrix:
        return sp.Matrix([sp.cos(a), sp.sin(a)])

    f = sp.Matrix([x, y])
    g = f - l_g * e(phi)
    a_ = f + l11 * e(phi + t1)
    b_ = f + l1 * e(phi + t1) + l22 * e(phi + t1 + t2)
    tip = f + l1 * e(phi + t1) + l2 * e(phi + t1 + t2)  # the end of link 2, where a payload sits
    qv = sp.Matrix(q)
    qdv = sp.Matrix(qd)

    def vel(point: sp.Matrix) -> sp.Matrix:
        return point.jacobian(qv) * qdv

    kinetic = (
        m0 * vel(g).dot(vel(g)) / 2
        + j0 * qd[2] ** 2 / 2
        + m1 * vel(a_).dot(vel(a_)) / 2
        + j1 * (qd[2] + qd[3]) ** 2 / 2
        + m2 * vel(b_).dot(vel(b_)) / 2
        + j2 * (qd[2] + qd[3] + qd[4]) ** 2 / 2
        + m_p * vel(tip).dot(vel(tip)) / 2
    )  # Eq. (12) (+ the payload's point mass); no potential energy in the horizontal plane
    mass = sp.hessian(kinetic, qdv)
    grad_qd = sp.Matrix([sp.diff(kinetic, v) for v in qd])
    velocity_terms = grad_qd.jacobian(qv) * qdv - sp.Matrix([sp.diff(kinetic, c) for c in q])
    # Virtual work of the wheel forces tau/r along the heading at the contact points.
    heading = e(phi)
    normal = sp.Matrix([-sp.sin(phi), sp.cos(phi)])
    columns = []
    for side in (1, -1):  # left wheel on the + side
        contact = g + side * b / 2 * normal
        columns.append(contact.jacobian(qv).T * heading / r)
    e_mat = sp.zeros(5, 4)
    e_mat[:, 0], e_mat[:, 1] = columns
    e_mat[3, 2] = e_mat[4, 3] = 1
    a_mat = sp.Matrix([[sp.sin(phi), -sp.cos(phi), l_g, 0, 0]])  # Eq. (11)
    args = (q, qd)
    return {
        "M": sp.lambdify(args, mass, "numpy"),
        "V": sp.lambdify(args, velocity_terms, "numpy"),
        "E": sp.lambdify(args, e_mat, "numpy"),
        "A": sp.lambdify(args, a_mat, "numpy"),
        "T": sp.lambdify(args, kinetic, "numpy"),
    }


def symbolic_torques(sym: dict, q: object, q_dot: object, q_ddot: object) -> object:
    """Eq. (14) solved with the symbolic M, V, E, A at each sample: S^T E tau = S^T (M a + V), A S = 0."""
    import numpy as np
    from scipy.linalg import null_space

    out = []
    for qi, vi, ai in zip(q, q_dot, q_ddot):
        m, h = np.array(sym["M"](qi, vi), dtype=float), np.array(sym["V"](qi, vi), dtype=float).ravel()
        e, s = np.array(sym["E"](qi, vi), dtype=float), null_space(np.array(sym["A"](qi, vi), dtype=float))
        out.append(np.linalg.solve(s.T @ e, s.T @ (m @ ai + h)))
    return np.array(out)
