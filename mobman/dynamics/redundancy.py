"""Which torques redundant motors deliver: the minimum-norm solution, or the one of least peak utilisation.

A base with more motors than free motions (four mecanum wheels for three, PR2's twelve caster motors for five)
has a family of torques tau + N z that produce the same motion, N an orthonormal basis of the internal torques
(S^T E N = 0: :func:`mobman.dynamics.bases.internal_torques`). Eq. (14)'s pseudo-inverse gives the minimum-norm
member (tau orthogonal to N). ``minimum_peak`` picks, state by state, the member whose largest utilisation
max_i |tau_i + (N z)_i| / L_i (L_i the motor's effort limit) is least: a linear programme in (z, s)

    minimise s  subject to  -s L_i <= tau_i + (N z)_i <= s L_i,

then, among its minimisers, the one nearest the minimum-norm torques (least |z|, a small quadratic programme
with s fixed at the optimum), so that the choice is unique and the torques vary continuously where the active
motors do not change. The internal torques do no work on the motion (they lie in the null space of S^T E), so
the power sum(tau q_dot) is the same for every member.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mobman.errors import DynamicsError

Arr = NDArray[np.float64]
INVOLVED_TOL = 1e-12
"""[-] A motor takes part in the internal torques when its row of N is larger than this."""
PEAK_SLACK = 1e-9
"""[-] Relative slack on the optimal peak in the tie-break (the quadratic programme's feasible set)."""


def minimum_peak(tau: Arr, internal: Arr, limits: Arr, names: tuple[str, ...]) -> Arr:
    """The efforts (N, m) of least peak utilisation among tau + N z (module docstring), state by state.

    Args:
        tau: (N, m) efforts [N m or N] of one solution (the minimum-norm one).
        internal: (N, m, r) orthonormal bases of the internal torques.
        limits: (m,) effort limits L_i [N m or N] (inf or 0: none).
        names: the m motors, for errors.
    """
    from scipy.optimize import linprog, minimize

    involved = np.flatnonzero(np.max(np.abs(internal), axis=(0, 2)) > INVOLVED_TOL)
    missing = [names[i] for i in involved if not (np.isfinite(limits[i]) and limits[i] > 0)]
    if missing:
        raise DynamicsError(
            "redundancy = 'minimum_peak' weighs each motor by its effort limit, and the URDF gives none for "
            f"{', '.join(missing)}: give them in [limits] or keep the minimum-norm torques"
        )
    out = np.array(tau, dtype=float, copy=True)
    lim = limits[involved]
    for k in range(len(tau)):
        t, n = tau[k, involved], internal[k][involved]
        r = n.shape[1]
        if r == 0 or not np.any(n):
            continue
        # variables (z, s): minimise s; n z - s L <= -t and -n z - s L <= t
        a_ub = np.block([[n, -lim[:, None]], [-n, -lim[:, None]]])
        b_ub = np.concatenate([-t, t])
        cost = np.zeros(r + 1)
        cost[-1] = 1.0
        bounds = [(None, None)] * r + [(0.0, None)]
        lp = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
        if lp.status != 0:
            raise DynamicsError(f"the least-peak torques' linear programme failed at sample {k}: {lp.message}")
        peak = float(lp.x[-1]) * (1.0 + PEAK_SLACK) + PEAK_SLACK
        bound = peak * lim

        def gap(z: Arr, n: Arr = n, t: Arr = t, bound: Arr = bound) -> Arr:
            u = t + n @ z
            return np.concatenate([bound - u, bound + u])

        def jac(z: Arr, n: Arr = n) -> Arr:
            return np.vstack([-n, n])

        start = lp.x[:r]
        box = [{"type": "ineq", "fun": gap, "jac": jac}]
        qp = minimize(lambda z: float(z @ z), start, jac=lambda z: 2.0 * z, method="SLSQP", constraints=box,
                      options={"ftol": 1e-14, "maxiter": 200})  # fmt: skip
        z = qp.x if qp.success and np.all(gap(qp.x) >= -1e-9 * (1.0 + np.tile(bound, 2))) else start
        out[k, involved] = t + n @ z
    return out
