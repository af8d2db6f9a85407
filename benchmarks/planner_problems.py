"""Planner problems: the benchmarks' workload (planning.py, planner_digest.py), also the planner tests'."""

from __future__ import annotations

import numpy as np

SAME_RTOL = 1e-12  # float planner vs batch planner: durations, relative


SAME_ATOL = 1e-12  # segment durations [s] and sampled states, relative to 1 + the profile's scale


def problems(rng, n: int, boundary: bool = True) -> list[np.ndarray]:
    """Random limits (0.1 to 31.6), moves within +-5 and boundary states inside the limits (or at rest:
    ``boundary`` False), those of the ``n`` drawn that are reachable: (p0, v0, a0, pf, vf, af, j, a, v)."""
    j, a, v = (10 ** rng.uniform(-1, 1.5, n) for _ in range(3))
    v0, vf = rng.uniform(-1, 1, (2, n)) * v
    a0, af = rng.uniform(-1, 1, (2, n)) * a
    p0, pf = rng.uniform(-5, 5, (2, n))
    if not boundary:
        v0, vf, a0, af = (np.zeros(n) for _ in range(4))
    ok = (np.abs(v0 + a0 * np.abs(a0) / (2 * j)) <= v) & (np.abs(vf - af * np.abs(af) / (2 * j)) <= v)
    return [x[ok] for x in (p0, v0, a0, pf, vf, af, j, a, v)]


def edge_cases():
    j, a, v = 2.0, 1.0, 1.0
    cases = [
        (0.0, 0, 0, 1e-9, 0, 0),  # tiny move
        (0.0, 0.9, 0.5, 0.1, 0, 0),  # fast towards a near target: overshoot, come back
        (0.0, 0.8, 0.0, -0.5, -0.3, 0.2),  # moving away from the target
        (0.0, -0.5, -0.9, 3.0, 0.9, 0.0),  # asymmetric states, both limits
        (1.0, 0.5, 0.0, 1.0, -0.5, 0.0),  # same place, reversed velocity
        (0.0, 1.0, 0.0, 5.0, 1.0, 0.0),  # cruise at the limit
        (0.0, 0.0, 1.0, 0.0, 0.0, -1.0),  # acceleration limits at both ends, no move
        (0.0, 0.5, 0.0, 0.0, 0.5, 0.0),  # moving, no displacement, same velocity
    ]
    return [x + (j, a, v) for x in cases]
