"""Planning and evaluation throughput of the soft-motion planner, against ruckig in the same run.

    python benchmarks/planning.py [--problems 100000] [--single 500] [--repeat 3] [--counts 1,10,...]
    python benchmarks/planning.py --cold-only    # only the empty-cache rows (issue 23)
    python benchmarks/planning.py --cold-only --counts 1 --thread-compile    # and numba in a thread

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

The single calls and the batch with boundary states are timed twice: first
on the Python planner, then on the compiled one (the library of
:mod:`mobman.trajectories.jerk.compiled`); the time a fresh process takes to
import it is printed between. The goals are for the compiled planner.

Empty cache (issue 23): fresh processes each plan N single problems with
boundary states (``--counts``), three ways: the Python planner alone
(``MOBMAN_PLANNER=python``), an empty cache (a new temporary
``MOBMAN_CACHE_DIR``, so the library is built in the background while the
Python planner answers), and the compiled planner loaded before the loop.
Goals: the empty cache at most 1.1x the Python planner's loop for every N,
and, once the library is in use, as fast per problem as the compiled one.
The same for N problems planned in batches of ``--batch-size`` (``--batch-counts``):
a batch begun in Python is finished by the compiled planner once it is in use.

Every time is the best of ``--repeat`` runs (the machine is shared).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import ruckig

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.planner_problems import problems  # noqa: E402
from mobman import TrajectoryError, soft_motion  # noqa: E402
from mobman.trajectories.jerk import compiled, planner  # noqa: E402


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
    """Seconds a new process takes to import and check the compiled planner's library [s]."""
    code = (
        "from mobman.trajectories.jerk import compiled, planner\nimport time\nstart = time.perf_counter()\n"
        "assert planner.load()\nprint(time.perf_counter() - start)"
    )
    return float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)


COLD = """
import json, sys, time
import numpy as np
from mobman import soft_motion
from mobman.trajectories.jerk import planner
rows, n, mode, size = np.load(sys.argv[1]).tolist(), int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
if mode == "compiled":
    assert planner.load()
switch, start = None, time.perf_counter()
if size:  # batches of `size` problems (synchronize=False)
    table = np.array(rows).T
    for first in range(0, n, size):
        p = table[:, [k % len(rows) for k in range(first, min(first + size, n))]]
        soft_motion(p[0], p[3], jmax=p[6], amax=p[7], vmax=p[8], v0=p[1], a0=p[2], vf=p[4], af=p[5],
                    synchronize=False)
        if switch is None and planner.active().name == "compiled":
            switch = (min(first + size, n), time.perf_counter())
for i in range(0 if size else n):
    p = rows[i % len(rows)]
    soft_motion(p[0], p[3], jmax=p[6], amax=p[7], vmax=p[8], v0=p[1], a0=p[2], vf=p[4], af=p[5])
    if switch is None and planner.active().name == "compiled":
        switch = (i + 1, time.perf_counter())
end = time.perf_counter()
after = (end - switch[1]) / (n - switch[0]) if switch and switch[0] < n else None
print(json.dumps({"loop": end - start, "switch": switch and switch[0], "after": after,
                  "numba": "numba" in sys.modules}))
"""


def cold_process(rows: Path, n: int, mode: str, size: int = 0) -> dict:
    """One fresh process planning n single problems (or n in batches of ``size``): its loop's time [s], its
    whole wall time [s], when the compiled planner took over and its time per problem after that [s]."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    with tempfile.TemporaryDirectory() as empty:
        if mode == "python":
            env["MOBMAN_PLANNER"] = "python"
        elif mode == "empty":
            env["MOBMAN_CACHE_DIR"] = env["NUMBA_CACHE_DIR"] = empty
        start = time.perf_counter()
        run = subprocess.run([sys.executable, "-c", COLD, str(rows), str(n), mode, str(size)], env=env,
                             capture_output=True, text=True, check=True)  # fmt: skip
        out = json.loads(run.stdout)
        out["wall"] = time.perf_counter() - start
    return out


def thread_compile(general: list) -> None:
    """Why the library is built in a subprocess: numba compiling the kernel in a thread of the planning
    process holds the GIL for long stretches. Prints the Python planner's rate alone and while a thread
    compiles, and the longest pause between two of its calls."""
    import threading

    import numba

    rows = [tuple(x) for x in np.array([x[:2000] for x in general]).T.tolist()]

    def plan(seconds: float) -> tuple[int, float]:
        count, longest, end = 0, 0.0, time.perf_counter() + seconds
        last = time.perf_counter()
        while last < end:
            planner.PYTHON.solve(*rows[count % len(rows)])
            count += 1
            now = time.perf_counter()
            longest, last = max(longest, now - last), now
        return count, longest

    alone, gap = plan(3.0)
    print(f"\nPython planner alone: {alone / 3.0:.0f} calls/s, longest pause {gap * 1e3:.1f} ms", flush=True)
    took: list[float] = []

    def build() -> None:
        start = time.perf_counter()
        kernel = compiled._compile(numba)
        kernel["solve_many"](*(np.array([x]) for x in compiled.CHECKS[0]), np.empty((1, 7)), np.empty(1), np.empty(1))
        took.append(time.perf_counter() - start)

    worker = threading.Thread(target=build)
    start = time.perf_counter()
    worker.start()
    count, gap = 0, 0.0
    while worker.is_alive():
        c, g = plan(0.2)
        count, gap = count + c, max(gap, g)
    rate = count / (time.perf_counter() - start)
    print(f"while numba compiles in a thread ({took[0]:.1f} s): {rate:.0f} calls/s ({rate / (alone / 3.0):.2f}x), "
          f"longest pause {gap * 1e3:.0f} ms", flush=True)


def cold_rows(general: list, counts: list[int], repeat: int, size: int = 0) -> None:
    """The empty-cache rows: each N planned by the Python planner alone, with an empty cache, compiled (single
    calls, or batches of ``size`` problems)."""
    assert planner.load(), "numba did not compile the planner"  # the compiled rows find the library built
    what = f"in batches of {size} (synchronize=False)" if size else "single calls"
    print(f"\nempty cache (issue 23): fresh processes planning N problems with boundary states, {what}", flush=True)
    print(f"{'N':>8} {'python [s]':>11} {'empty [s]':>11} {'ratio':>7} {'compiled [s]':>13} "
          f"{'switched at':>12} {'us/call after':>14} {'compiled us/call':>17}  goal <= 1.1x")  # fmt: skip
    with tempfile.TemporaryDirectory() as d:
        rows = Path(d) / "problems.npy"
        np.save(rows, np.array([x[:2000] for x in general]).T)
        for n in counts:
            runs: dict[str, list[dict]] = {"python": [], "empty": [], "compiled": []}
            for _ in range(repeat if n <= 10_000 else 1):  # interleaved: the machine's load drifts
                for mode, done in runs.items():
                    done.append(cold_process(rows, n, mode, size))
            python, empty, fast = (min(runs[m], key=lambda r: r["loop"]) for m in ("python", "empty", "compiled"))
            assert not empty["numba"], "the planning process imported numba"
            ratio = empty["loop"] / python["loop"]
            after = f"{empty['after'] * 1e6:14.2f}" if empty["after"] else f"{'-':>14}"
            switched = f"{empty['switch']:>12}" if empty["switch"] else f"{'-':>12}"
            verdict = "met" if ratio <= 1.1 else "NOT met"
            line = (f"{n:>8} {python['loop']:>11.4f} {empty['loop']:>11.4f} {ratio:>6.2f}x {fast['loop']:>13.4f} "
                    f"{switched} {after} {fast['loop'] / n * 1e6:>17.2f}  {verdict}")  # fmt: skip
            ROWS.append((line, ratio <= 1.1))
            print(line, flush=True)
            print(f"{'':8} whole processes: python {python['wall']:.3f} s, empty cache {empty['wall']:.3f} s "
                  f"({empty['wall'] / python['wall']:.2f}x), compiled {fast['wall']:.3f} s; empty cache / compiled "
                  f"loop {empty['loop'] / fast['loop']:.1f}x", flush=True)  # fmt: skip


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
    parser.add_argument("--counts", default="1,10,100,1000,10000,100000,400000",
                        help="N of the empty-cache rows (comma-separated)")  # fmt: skip
    parser.add_argument("--cold-only", action="store_true", help="only the empty-cache rows")
    parser.add_argument("--batch-counts", default="1000,10000,100000",
                        help="N of the empty-cache rows planned in batches (comma-separated; empty: none)")  # fmt: skip
    parser.add_argument("--batch-size", type=int, default=1000, help="problems per batch of those rows")
    parser.add_argument("--thread-compile", action="store_true",
                        help="also: the Python planner while numba compiles in a thread (not the design)")  # fmt: skip
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    r = args.repeat
    print(f"soft-motion planning, ruckig {getattr(ruckig, '__version__', '')} as baseline, best of {r} runs")
    print(f"{'':44} {'mobman':>10} {'ruckig':>10} {'ratio':>9}  {'goal (ratio)':<26}")
    print(f"{'':44} {'us/item':>10} {'us/item':>10}")

    rest, general = problems(rng, args.problems, False), problems(rng, args.problems, True)
    if args.thread_compile:
        thread_compile(general)
    if args.cold_only:
        cold_rows(general, [int(x) for x in args.counts.split(",") if x], r)
        cold_rows(general, [int(x) for x in args.batch_counts.split(",") if x], r, args.batch_size)
        return
    s = args.single
    os.environ["MOBMAN_PLANNER"] = "python"  # first the Python planner, with no compiled planner loaded on the way
    few = [x[:s].tolist() for x in general]
    ours, theirs = best_of(r, single_calls, few), best_of(r, ruckig_loop, *few)
    row(f"  in Python: single call, boundary states ({s})", s, ours, theirs, "(shown)", None)
    some = [x[: 10 * s] for x in general]
    ours, theirs = best_of(r, batch, some), best_of(r, ruckig_loop, *some)
    row(f"  in Python: batch mode, boundary states ({10 * s})", 10 * s, ours, theirs, "(shown)", None)
    del os.environ["MOBMAN_PLANNER"]
    start = time.perf_counter()
    assert planner.load(), "numba did not compile the planner"
    print(f"compiled planner: {compiled.library_path()} (found or built here in {time.perf_counter() - start:.1f} s)")
    loading = min(load_in_fresh_process() for _ in range(r))
    print(f"importing and checking it in a fresh process: {loading * 1e3:.1f} ms; the rows below use it", flush=True)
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
    cold_rows(general, [int(x) for x in args.counts.split(",") if x], r)
    cold_rows(general, [int(x) for x in args.batch_counts.split(",") if x], r, args.batch_size)
    verdicts = [met for _, met in ROWS if met is not None]
    print(f"goals: {sum(verdicts)} met, {len(verdicts) - sum(verdicts)} not met")


if __name__ == "__main__":
    main()
