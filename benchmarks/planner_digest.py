"""A digest of the planner's results on the 24,153-problem check, to compare commits bit for bit.

    python benchmarks/planner_digest.py

The problems: random limits (0.1 to 31.6) and boundary states inside them, moves within +-5 (the
tests' distribution, 40,000 drawn with seed 51, of which 24,153 are reachable). Printed: a SHA-256 of
every segment duration, sign and duration found, by the Python planner and by the compiled one (built
or found first), and of batch mode's results; equal digests on two commits mean bitwise equal results.
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.planner_problems import problems  # noqa: E402
from mobman import soft_motion  # noqa: E402
from mobman.trajectories.jerk import jerk_limited, one_axis, planner  # noqa: E402


def digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for x in arrays:
        h.update(np.ascontiguousarray(x, dtype=np.float64).tobytes())
    return h.hexdigest()[:16]


def main() -> None:
    args = problems(np.random.default_rng(51), 40_000)
    n = len(args[0])
    rows = list(zip(*(x.tolist() for x in args)))
    python = [one_axis.solve(*p) for p in rows]
    seg = np.array([t for _, t, _, _ in python])
    sign, total = np.array([s for _, _, s, _ in python]), np.array([d for _, _, _, d in python])
    found = sum(f for f, _, _, _ in python)
    print(f"{n} problems, {found} with a profile")
    print(f"Python planner:   {digest(seg, sign, total)}")
    if not planner.load():
        print("compiled planner: not available")
        return
    fast = [planner.active().solve(*p) for p in rows]
    parts = (np.array([t for _, t, _, _ in fast]), np.array([s for _, _, s, _ in fast]),
             np.array([d for _, _, _, d in fast]))  # fmt: skip
    print(f"compiled planner: {digest(*parts)}")
    b_seg, b_jerks, b_total = jerk_limited.time_optimal(*args)
    print(f"batch mode:       {digest(b_seg, b_jerks[:, 0] / args[6], b_total)}")
    p0, v0, a0, pf, vf, af, j, a, v = args
    rest = soft_motion(np.zeros(n), pf - p0, jmax=j, amax=a, vmax=v, synchronize=False)
    print(f"rest to rest (batch, not compared above): {digest(rest.segment_durations, rest.segment_jerks)}")


if __name__ == "__main__":
    main()
