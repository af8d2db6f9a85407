"""Sweep throughput: cases per second on 1 and 2 local workers and a 2-worker Dask LocalCluster,
beside a loop of ``mobman torques`` subprocess calls on the same cases (figures and animation off).

    python benchmarks/sweep.py [--cases N]
    python benchmarks/sweep.py --scaling [40,10000]  # issue 23: total time against compute time

Runs the example sweep (TIAGo without its hand, payload x arm speed, 231
cases; ``--cases`` keeps the first N) and prints, per executor, the cases per
second of the computation (validation of each value of each key, done once
before any run, is timed on its own), the scheduling overhead (1 - worker time / (workers
x wall time)), the wall-clock and CPU time per case inside the workers (they
differ when other processes share the cores) and the parallel efficiency on 2 workers (rate on 2 / (2 x rate
on 1); goal: at least 80 %). The machine's load average is printed too: on a
shared machine other processes take cores, and the efficiency shows it. The
cluster is started (loopback only, no dashboard) and warmed up on a few cases
before it is timed, as an existing cluster would be; it is closed at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mobman.sweep.run import SweepOptions, SweepRun, run_sweep, validate  # noqa: E402
from mobman.sweep.spec import Sweep, load_sweep  # noqa: E402

EXAMPLE = ROOT / "examples" / "tiago_payload_speed.toml"
SUBPROCESS_CASES = 3


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {value!r} as TOML")


def toml_text(data: dict, prefix: str = "") -> str:
    """A scenario's tables as TOML (enough for scenarios: scalars, lists, nested tables)."""
    lines = [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    text = "\n".join(lines) + "\n"
    for k, v in data.items():
        if isinstance(v, dict):
            name = f"{prefix}{json.dumps(k)}"
            text += f"\n[{name}]\n" + toml_text(v, name + ".")
    return text


def _run(label: str, sweep: Sweep, out: Path, options: SweepOptions) -> SweepRun:
    run = run_sweep(sweep, out, options)
    rate = run.computed / run.wall
    overhead = 1.0 - run.busy / (run.workers * run.wall)
    print(
        f"{label:<34} {run.computed:>6} {run.chunks:>7} {run.wall:>9.2f} {rate:>10.1f} {100 * overhead:>11.1f} "
        f"{1e3 * run.busy / run.computed:>12.1f} {1e3 * run.cpu / run.computed:>11.1f}",
        flush=True,
    )
    return run


def _cpu_efficiency(one: SweepRun, many: SweepRun) -> float:
    """Parallel efficiency without the other processes' share of the cores: CPU time per case on one worker over
    that on many, times the share of the wall time the workers were busy (1 - scheduling overhead)."""
    return (one.cpu / one.computed) / (many.cpu / many.computed) * many.busy / (many.workers * many.wall)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=None, help="keep the first N cases of the example")
    args = parser.parse_args()
    sweep = load_sweep(EXAMPLE)
    if args.cases:
        sweep = replace(sweep, cases=sweep.cases[: args.cases])
    start = time.perf_counter()
    validate(sweep)  # also loads TIAGo once; forked workers inherit it, Dask workers load it themselves
    checked = time.perf_counter() - start
    print(f"{EXAMPLE.name}: {len(sweep.cases)} cases; validating each value of each key took {checked:.2f} s "
          f"({len(sweep.cases) / checked:.0f} cases/s); load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} CPUs")  # fmt: skip
    print(
        f"{'executor':<34} {'cases':>6} {'chunks':>7} {'wall [s]':>9} {'cases/s':>10} {'overhead %':>11} "
        f"{'ms/case wall':>12} {'ms/case CPU':>11}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        one = _run("1 worker (this process)", sweep, out / "one", SweepOptions(workers=1))
        two = _run("2 local worker processes", sweep, out / "two", SweepOptions(workers=2))
        from distributed import LocalCluster

        with LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
        ) as cluster:
            warm = replace(sweep, cases=sweep.cases[:4])
            run_sweep(warm, out / "warm", SweepOptions(scheduler=cluster.scheduler_address, chunk_size=1))
            dask = _run(
                "Dask LocalCluster, 2 workers", sweep, out / "dask", SweepOptions(scheduler=cluster.scheduler_address)
            )
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        start = time.perf_counter()
        for case in sweep.cases[:SUBPROCESS_CASES]:
            scenario = out / f"case_{case.index}.toml"
            scenario.write_text(toml_text({**case.data, "outputs": {"figures": False, "animation": False}}))
            command = [sys.executable, "-m", "mobman", "torques", str(scenario), "--out", str(out / f"c{case.index}")]
            subprocess.run(command, env=env, check=True, capture_output=True, cwd=sweep.base)
        loop = SUBPROCESS_CASES / (time.perf_counter() - start)
    print(f"{'mobman torques loop (subprocesses)':<34} {SUBPROCESS_CASES:>6} {'-':>7} "
          f"{SUBPROCESS_CASES / loop:>9.2f} {loop:>10.2f} {'-':>11}")  # fmt: skip
    rate = {name: run.computed / run.wall for name, run in (("one", one), ("two", two), ("dask", dask))}
    print(
        f"1 worker: {rate['one'] / loop:.0f}x the mobman torques loop (figures and animation off, result.csv written)"
    )
    for name, label in (("two", "2 local workers"), ("dask", "the 2-worker LocalCluster")):
        run = two if name == "two" else dask
        print(f"parallel efficiency on {label}: {100 * rate[name] / (2 * rate['one']):.0f} % wall-clock "
              f"(goal: at least 80 %); {100 * _cpu_efficiency(one, run):.0f} % from CPU time "
              "(what free cores would give)")  # fmt: skip


def _scaled(cases: int) -> Sweep:
    """``cases`` cases of the paper's robot (a 3.5 s motion at dt = 0.05 s: 71 samples), payload x joint speed."""
    side = max(k for k in range(1, int(cases**0.5) + 1) if cases % k == 0)  # side x (cases / side): exactly `cases`
    data = {
        "scenario": str(ROOT / "examples" / "paper.toml"),
        "vary": {
            "time.dt": [0.05],
            "payload.mass": {"start": 0.0, "stop": 2.0, "num": side},
            "joints.joint_1.vmax": {"start": 0.5, "stop": 1.5, "num": cases // side},
        },
    }
    from mobman.sweep.spec import sweep_from_data

    return sweep_from_data(data, ROOT / "examples", f"paper x {cases}")


def _tiago(cases: int) -> Sweep:
    """``cases`` cases of TIAGo's arc (``examples/tiago_arc.toml``: 201 samples of a 15-velocity model), payload x
    arm speed: the sweep the issue timed (40 of them: 0.9 s of compute, 10.1 s wall then)."""
    side = max(k for k in range(1, int(cases**0.5) + 1) if cases % k == 0)
    data = {
        "scenario": str(ROOT / "examples" / "tiago_arc.toml"),
        "vary": {
            "payload.mass": {"start": 0.0, "stop": 2.0, "num": side},
            "joints.arm_1_joint.vmax": {"start": 0.4, "stop": 0.8, "num": cases // side},
        },
    }
    from mobman.sweep.spec import sweep_from_data

    return sweep_from_data(data, ROOT / "examples", f"tiago_arc x {cases}")


GOAL = 1.5  # issue 23: the whole sweep within this many times the compute it reports


def scaling(sizes: tuple[int, ...] = (40, 10_000)) -> None:
    """Issue 23's goal: the whole ``run_sweep`` (validation, workers, parts, table) within 1.5x the compute time the
    sweep reports (the workers' busy time over their number), for 40 and 10 000 cases, locally and on Dask: the
    paper's robot (71 samples a case), and for the sizes up to 1000 also TIAGo's arc (the issue's 40 cases)."""
    import resource

    from distributed import LocalCluster

    print(
        f"load average {os.getloadavg()[0]:.1f} (1 min) on {os.cpu_count()} CPUs at the start; the parent's CPU "
        "[s] (this process: validation, chunks, scheduling, parts, table) and its time per case beside the workers'"
    )
    print(f"{'sweep':<18} {'executor':<26} {'cases':>6} {'total [s]':>10} {'compute [s]':>12} {'ratio':>6} "
          f"{'cases/s/worker':>15} {'worker CPU':>11} {'parent CPU':>11} {'parent ms/case':>15}  "
          "(goal: ratio <= 1.5)")  # fmt: skip
    with (
        tempfile.TemporaryDirectory() as tmp,
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
        ) as cluster,
    ):
        out = Path(tmp)
        warm = _scaled(4)
        run_sweep(warm, out / "warm", SweepOptions(scheduler=cluster.scheduler_address, chunk_size=1))
        goals = []
        sweeps = [_scaled(n) for n in sizes] + [_tiago(n) for n in sizes if n <= 1000]
        for sweep in sweeps:
            n = len(sweep.cases)
            dask = SweepOptions(scheduler=cluster.scheduler_address)
            for label, options in (("2 local workers", SweepOptions(workers=2)), ("Dask LocalCluster, 2", dask)):
                start, before = time.perf_counter(), resource.getrusage(resource.RUSAGE_SELF)
                run = run_sweep(sweep, out / f"{sweep.source.split()[0]}-{n}-{label[:4]}", options)
                total, after = time.perf_counter() - start, resource.getrusage(resource.RUSAGE_SELF)
                parent = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
                compute = run.busy / run.workers
                print(f"{sweep.source:<18} {label:<26} {run.computed:>6} {total:>10.2f} {compute:>12.2f} "
                      f"{total / compute:>6.2f} {run.computed / run.busy:>15.1f} {run.cpu:>11.2f} {parent:>11.2f} "
                      f"{1e3 * parent / run.computed:>15.2f}", flush=True)  # fmt: skip
                goals.append((f"{run.computed} cases of {sweep.source.split(' x ')[0]}, {label}", total / compute))
    for label, ratio in goals:
        print(f"GOAL sweep of {label}: total within {GOAL:g}x the compute -> {ratio:.2f}x, "
              f"{'met' if ratio <= GOAL else 'NOT met'}")  # fmt: skip
    print(
        f"load average {os.getloadavg()[0]:.1f} (1 min) at the end (on a loaded machine the workers wait for "
        "cores inside their compute time, which flatters the ratio: read the parent's CPU per case too)"
    )


if __name__ == "__main__":
    if "--scaling" in sys.argv:  # --scaling [N,N...]: the sweep sizes (default 40,10000)
        at = sys.argv.index("--scaling") + 1
        sizes = sys.argv[at] if at < len(sys.argv) and not sys.argv[at].startswith("-") else "40,10000"
        scaling(tuple(int(n) for n in sizes.split(",")))
    else:
        main()
