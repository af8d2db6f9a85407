"""Planning and evaluation throughput of the soft-motion planner, against ruckig in the same run.

    python benchmarks/planning.py [--problems 100000]

Prints problems per second for
- single calls: ``soft_motion`` once per problem, beside ruckig's Python
  per-call loop (``Ruckig.calculate``) over the same problems;
- batch mode: all problems in one ``soft_motion(..., synchronize=False)``
  call, rest-to-rest and with random boundary states, beside the ruckig loop;
and samples per second of ``traj.at`` (exact piecewise-cubic evaluation).
Goals: batch mode at least as fast per problem as ruckig's loop; evaluation
above 10 million samples per second.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import ruckig

from mobman import soft_motion


def ruckig_loop(p0, v0, a0, pf, vf, af, j, a, v) -> float:
    """Seconds for ruckig to plan every problem, one Python call each."""
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    traj = ruckig.Trajectory(1)
    start = time.perf_counter()
    for i in range(len(p0)):
        inp.current_position, inp.current_velocity, inp.current_acceleration = [p0[i]], [v0[i]], [a0[i]]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [pf[i]], [vf[i]], [af[i]]
        inp.max_jerk, inp.max_acceleration, inp.max_velocity = [j[i]], [a[i]], [v[i]]
        otg.calculate(inp, traj)
    return time.perf_counter() - start


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def row(label: str, count: int, seconds: float, baseline: float | None, unit: str = "problems/s") -> None:
    ratio = f"{baseline / seconds:8.2f}x" if baseline else ""
    print(f"{label:52} {count / seconds:>14,.0f} {unit:<11} {seconds / count * 1e6:>9.3f} us {ratio}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", type=int, default=100_000)
    parser.add_argument("--single", type=int, default=500, help="problems for the single-call loop")
    args = parser.parse_args()
    n = args.problems
    rng = np.random.default_rng(0)
    j, a, v = (10 ** rng.uniform(-1, 1.5, n) for _ in range(3))
    p0, pf = rng.uniform(-5, 5, (2, n))
    zero = np.zeros(n)
    v0, vf = rng.uniform(-1, 1, (2, n)) * v
    a0, af = rng.uniform(-1, 1, (2, n)) * a
    ok = (np.abs(v0 + a0 * np.abs(a0) / (2 * j)) <= v) & (np.abs(vf - af * np.abs(af) / (2 * j)) <= v)
    general = [x[ok] for x in (p0, v0, a0, pf, vf, af, j, a, v)]
    m = len(general[0])

    print(f"soft-motion planning, ruckig {ruckig.__version__ if hasattr(ruckig, '__version__') else ''} as baseline")
    print(f"{'':52} {'throughput':>14} {'':<11} {'per item':>12} {'vs ruckig':>9}")
    s = args.single
    t_rk_single = ruckig_loop(p0[:s], zero[:s], zero[:s], pf[:s], zero[:s], zero[:s], j[:s], a[:s], v[:s])
    row(f"ruckig per-call loop, rest-to-rest ({s})", s, t_rk_single, None)
    t_single = timed(lambda: [soft_motion(p0[i], pf[i], jmax=j[i], amax=a[i], vmax=v[i]) for i in range(s)])
    row(f"mobman single calls, rest-to-rest ({s})", s, t_single, t_rk_single)
    t_single_g = timed(
        lambda: [
            soft_motion(general[0][i], general[3][i], jmax=general[6][i], amax=general[7][i], vmax=general[8][i],
                        v0=general[1][i], a0=general[2][i], vf=general[4][i], af=general[5][i])
            for i in range(min(s, 100))
        ]
    )  # fmt: skip
    t_rk_g_small = ruckig_loop(*(x[: min(s, 100)] for x in general))
    row(f"mobman single calls, boundary states ({min(s, 100)})", min(s, 100), t_single_g, t_rk_g_small)

    t_rk = ruckig_loop(p0, zero, zero, pf, zero, zero, j, a, v)
    row(f"ruckig per-call loop, rest-to-rest ({n})", n, t_rk, None)
    batch = None

    def plan_batch() -> None:
        nonlocal batch
        batch = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, synchronize=False)

    t_batch = timed(plan_batch)
    row(f"mobman batch mode, rest-to-rest ({n})", n, t_batch, t_rk)
    t_rk_g = ruckig_loop(*general)
    row(f"ruckig per-call loop, boundary states ({m})", m, t_rk_g, None)
    t_batch_g = timed(
        lambda: soft_motion(general[0], general[3], jmax=general[6], amax=general[7], vmax=general[8],
                            v0=general[1], a0=general[2], vf=general[4], af=general[5], synchronize=False)
    )  # fmt: skip
    row(f"mobman batch mode, boundary states ({m})", m, t_batch_g, t_rk_g)

    assert batch is not None
    times = np.linspace(0.0, float(np.max(batch.durations)), 100)
    t_eval = timed(lambda: batch.at(times))
    row(f"evaluation, {n} axes x {len(times)} times", n * len(times), t_eval, None, "samples/s")
    arm = soft_motion(np.zeros(6), rng.uniform(-2, 2, 6), jmax=2.0, amax=1.0, vmax=1.0)
    dense = np.linspace(0.0, arm.duration, 1_000_000)
    t_eval_arm = timed(lambda: arm.at(dense))
    row("evaluation, 6 synchronised axes x 1e6 times", 6 * len(dense), t_eval_arm, None, "samples/s")
    print(
        f"goals: batch rest-to-rest {t_rk / t_batch:.1f}x ruckig's loop (>= 1: "
        f"{'met' if t_batch <= t_rk else 'NOT met'}); evaluation "
        f"{min(n * len(times) / t_eval, 6 * len(dense) / t_eval_arm) / 1e6:.1f} M samples/s (> 10: "
        f"{'met' if min(n * len(times) / t_eval, 6 * len(dense) / t_eval_arm) > 1e7 else 'NOT met'})"
    )


if __name__ == "__main__":
    main()
