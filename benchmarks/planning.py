"""Planning and evaluation throughput of the soft-motion planner, against ruckig in the same run.

    python benchmarks/planning.py [--problems 100000] [--single 500] [--repeat 3]

Each figure is printed beside ruckig's on the same problems, with the ratio
and the goal (issue 11):

- single calls, one axis: ``soft_motion`` once per problem against ruckig's
  Python per-call loop (``Ruckig.calculate``); goals: rest to rest at most
  3x ruckig's time per call, with boundary states at most 10x;
- single calls, 6 synchronised axes, against ``Ruckig(6)`` (no goal; shown);
- batch mode: all problems in one ``soft_motion(..., synchronize=False)``
  call, rest to rest and with random boundary states, against the ruckig
  loop; goal: at least as fast per problem;
- evaluation: samples per second of ``traj.at`` (exact piecewise cubics)
  against ruckig's ``at_time`` loop; goal: above 10 million samples/s.

The single calls with boundary states and the batch with boundary states are
timed twice: first on the Python (and NumPy) planner, then on the compiled
planner (:mod:`mobman.trajectories.jerk.compiled`, which a process loads after
half a second of Python planning); the time a fresh process takes to load it
is printed between. The goals are for the compiled planner.

Every time is the best of ``--repeat`` runs (the machine is shared).
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import time

import numpy as np
import ruckig

from mobman import TrajectoryError, soft_motion
from mobman.trajectories.jerk import compiled


def best_of(repeat: int, fn, *args) -> float:
    """Shortest wall time of ``repeat`` runs of ``fn(*args)`` [s]."""
    out = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn(*args)
        out = min(out, time.perf_counter() - start)
    return out


def ruckig_loop(p0, v0, a0, pf, vf, af, j, a, v) -> None:
    """ruckig plans every problem, one Python call each (inputs set per call, as a user would)."""
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    traj = ruckig.Trajectory(1)
    for i in range(len(p0)):
        inp.current_position, inp.current_velocity, inp.current_acceleration = [p0[i]], [v0[i]], [a0[i]]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [pf[i]], [vf[i]], [af[i]]
        inp.max_jerk, inp.max_acceleration, inp.max_velocity = [j[i]], [a[i]], [v[i]]
        otg.calculate(inp, traj)


def ruckig_multi(problems) -> None:
    """ruckig plans each n-axis problem (its own time synchronisation), one call each."""
    n = len(problems[0][0])
    otg = ruckig.Ruckig(n)
    inp = ruckig.InputParameter(n)
    traj = ruckig.Trajectory(n)
    for p0, v0, a0, pf, vf, af, j, a, v in problems:
        inp.current_position, inp.current_velocity, inp.current_acceleration = p0, v0, a0
        inp.target_position, inp.target_velocity, inp.target_acceleration = pf, vf, af
        inp.max_jerk, inp.max_acceleration, inp.max_velocity = j, a, v
        otg.calculate(inp, traj)


def single_calls(args) -> None:
    p0, v0, a0, pf, vf, af, j, a, v = args
    for i in range(len(p0)):
        soft_motion(p0[i], pf[i], jmax=j[i], amax=a[i], vmax=v[i], v0=v0[i], a0=a0[i], vf=vf[i], af=af[i])


def multi_calls(problems) -> None:
    for p0, v0, a0, pf, vf, af, j, a, v in problems:
        soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af)


def synchronises(problem) -> bool:
    """Can soft_motion time-synchronise these axes? (Some boundary states cannot be slowed to the slowest
    axis's duration by this planner's profiles; ruckig would use other profile shapes. Those are left out.)"""
    p0, v0, a0, pf, vf, af, j, a, v = problem
    try:
        soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af)
    except TrajectoryError:
        return False
    return True


def batch(args):
    p0, v0, a0, pf, vf, af, j, a, v = args
    return soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af, synchronize=False)


def load_in_fresh_process() -> float:
    """Seconds a new process takes to load the compiled planner (numba's import and its cache) [s]."""
    code = (
        "import time\nstart = time.perf_counter()\nfrom mobman.trajectories.jerk import compiled\n"
        "assert compiled.load()\nprint(time.perf_counter() - start)"
    )
    return float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)


def problems(rng, n: int, boundary: bool) -> list[np.ndarray]:
    """Random limits (0.1 to 31.6), moves within +-5, boundary states inside the limits (or at rest)."""
    j, a, v = (10 ** rng.uniform(-1, 1.5, n) for _ in range(3))
    p0, pf = rng.uniform(-5, 5, (2, n))
    v0, vf = rng.uniform(-1, 1, (2, n)) * v
    a0, af = rng.uniform(-1, 1, (2, n)) * a
    if not boundary:
        v0, vf, a0, af = (np.zeros(n) for _ in range(4))
    ok = (np.abs(v0 + a0 * np.abs(a0) / (2 * j)) <= v) & (np.abs(vf - af * np.abs(af) / (2 * j)) <= v)
    return [x[ok] for x in (p0, v0, a0, pf, vf, af, j, a, v)]


ROWS: list[tuple[str, bool | None]] = []


def row(label: str, count: int, ours: float, theirs: float, goal: str, met: bool | None, unit: str = "us") -> None:
    """One line: our time per item, ruckig's, our time / ruckig's, the goal and whether it is met."""
    per, ref = ours / count * 1e6, theirs / count * 1e6
    verdict = "" if met is None else ("met" if met else "NOT met")
    line = f"{label:44} {per:>10.3f} {ref:>10.3f} {per / ref:>8.2f}x  {goal:<26} {verdict}"
    ROWS.append((line, met))
    print(line, flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", type=int, default=100_000)
    parser.add_argument("--single", type=int, default=500, help="problems for the single-call loops")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure; the best is kept")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    r = args.repeat
    print(f"soft-motion planning, ruckig {getattr(ruckig, '__version__', '')} as baseline, best of {r} runs")
    print(f"{'':44} {'mobman':>10} {'ruckig':>10} {'ratio':>9}  {'goal (ratio)':<26}")
    print(f"{'':44} {'us/item':>10} {'us/item':>10}")

    rest, general = problems(rng, args.problems, False), problems(rng, args.problems, True)
    s = args.single
    compiled.BREAK_EVEN = math.inf  # first the Python planner, with no compiled planner loaded on the way
    few = [x[:s].tolist() for x in general]
    ours, theirs = best_of(r, single_calls, few), best_of(r, ruckig_loop, *few)
    row(f"  in Python: single call, boundary states ({s})", s, ours, theirs, "(shown)", None)
    n = len(general[0])
    ours, theirs = best_of(r, batch, general), best_of(r, ruckig_loop, *general)
    row(f"  in NumPy: batch mode, boundary states ({n})", n, ours, theirs, "(shown)", None)
    loading = min(load_in_fresh_process() for _ in range(r))
    print(f"loading the compiled planner in a fresh process (numba's import and cache): {loading:.2f} s", flush=True)
    start = time.perf_counter()
    assert compiled.load(), "numba did not compile the planner"
    print(f"loading it here: {time.perf_counter() - start:.2f} s; the rows below use it", flush=True)
    for label, data, limit in (("rest to rest", rest, 3.0), ("boundary states", general, 10.0)):
        few = [x[:s].tolist() for x in data]  # Python floats, as a user's loop would pass them
        ours = best_of(r, single_calls, few)
        theirs = best_of(r, ruckig_loop, *few)
        row(f"single call, 1 axis, {label} ({s})", s, ours, theirs, f"<= {limit:g}x ruckig", ours <= limit * theirs)

    m = 6
    for label, data in (("rest to rest", rest), ("boundary states", general)):
        k = min(s // 5, len(data[0]) // m)
        multi = [tuple(x[i * m : (i + 1) * m].tolist() for x in data) for i in range(k)]
        multi = [problem for problem in multi if synchronises(problem)]
        k = len(multi)
        ours = best_of(r, multi_calls, multi)
        theirs = best_of(r, ruckig_multi, multi)
        row(f"single call, {m} synchronised axes, {label} ({k})", k, ours, theirs, "(shown)", None)

    results = {}
    for label, data in (("rest to rest", rest), ("boundary states", general)):
        n = len(data[0])
        ours = best_of(r, batch, data)
        results[label] = batch(data)
        theirs = best_of(r, ruckig_loop, *data)
        row(f"batch mode, {label} ({n})", n, ours, theirs, "<= 1x ruckig's loop", ours <= theirs)

    traj = results["rest to rest"]
    times = np.linspace(0.0, float(np.max(traj.durations)), 100)
    n_samples = traj.n_axes * len(times)
    t_eval = best_of(r, lambda: traj.at(times))
    ref = ruckig.Ruckig(1)
    inp, out = ruckig.InputParameter(1), ruckig.Trajectory(1)
    inp.target_position, inp.max_jerk, inp.max_acceleration, inp.max_velocity = [1.0], [1.0], [1.0], [1.0]
    ref.calculate(inp, out)
    dense_rk = np.linspace(0.0, out.duration, 20_000)
    t_rk_eval = best_of(r, lambda: [out.at_time(float(x)) for x in dense_rk])
    rate = n_samples / t_eval
    row(f"evaluation, {traj.n_axes} axes x {len(times)} times", n_samples, t_eval,
        t_rk_eval / len(dense_rk) * n_samples, "> 10 M samples/s", rate > 1e7)  # fmt: skip
    print(f"{'':44} {rate / 1e6:>10.1f} M samples/s", flush=True)
    arm = soft_motion(np.zeros(6), rng.uniform(-2, 2, 6), jmax=2.0, amax=1.0, vmax=1.0)
    dense = np.linspace(0.0, arm.duration, 1_000_000)
    t_arm = best_of(r, lambda: arm.at(dense))
    rate_arm = 6 * len(dense) / t_arm
    row("evaluation, 6 synchronised axes x 1e6 times", 6 * len(dense), t_arm,
        t_rk_eval / len(dense_rk) * 6 * len(dense), "> 10 M samples/s", rate_arm > 1e7)  # fmt: skip
    print(f"{'':44} {rate_arm / 1e6:>10.1f} M samples/s", flush=True)
    verdicts = [met for _, met in ROWS if met is not None]
    print(f"goals: {sum(verdicts)} met, {len(verdicts) - sum(verdicts)} not met")


if __name__ == "__main__":
    main()
