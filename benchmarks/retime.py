"""Wall time of a time-optimal retiming per path, against toppra in the same run.

    python benchmarks/retime.py [--grids 100 1000 10000] [--repeat 3]

For the paper robot (examples/paper.toml, platform moving) and TIAGo
(examples/tiago_arc.toml) on 100, 1 000 and 10 000 grid points, it prints
the best of ``--repeat`` runs of

- mobman: ``retime()`` whole (coefficients at the grid and midpoints, the
  grid problem, the checks between grid points, the retimed motion sampled
  every 0.01 s with its torques), and its two main parts: the coefficients
  (three stacked states per point) and one solve of the grid problem;
- toppra: the same path, limits and grid (benchmarks/toppra_reference.py): its
  ``TOPPRA`` set-up, which evaluates the constraints (its inverse-dynamics
  callable, three states per grid point, one call each), and
  ``compute_parameterization`` (its Cython Seidel LP per stage);

and the ratio toppra / mobman per path (goal: at least 1). The durations
found are printed beside it.

A second table does the same on the ground (``--ground``, default on):
mobman's ``retime(ground=...)`` (tip margin 0.02 m, friction margin 0.1)
against toppra given mobman's ground rows as a generic second-order
constraint (``toppra_retime_ground``: its callable computes the ground
wrench itself), on examples/paper.toml and examples/tiago_dash.toml. A third
times the jerk-bounded refinement (``run_retime(jerk_bounded=True)``) on the
shipped examples and prints its duration beside the uniform scaling's and
the jerk-free optimum's.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import toppra

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.toppra_reference import duration, effort_constraints, toppra_retime_ground  # noqa: E402
from mobman import load_scenario  # noqa: E402
from mobman.retime import GeometricPath, path_coefficients, retime, solve_reachability, urdf_limits  # noqa: E402
from mobman.retime.between import DENSE, dense_points  # noqa: E402
from mobman.retime.ground import GroundOptions  # noqa: E402
from mobman.retime.report import run_retime  # noqa: E402


def best(repeat: int, fn, *args, **kwargs) -> tuple[float, object]:
    """The shortest wall time of ``repeat`` calls [s] and the last result."""
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn(*args, **kwargs)
        times.append(time.perf_counter() - start)
    return min(times), out


def toppra_parts(robot, path, s):
    """(set-up seconds, parameterisation seconds, duration) of toppra on the grid ``s``."""
    geo, constraints = effort_constraints(robot, path)
    t0 = time.perf_counter()
    algo = toppra.algorithm.TOPPRA(constraints, geo, gridpoints=s, solver_wrapper="seidel")
    t1 = time.perf_counter()
    _, sd, _, _ = algo.compute_parameterization(0.0, 0.0, return_data=True)
    t2 = time.perf_counter()
    return t1 - t0, t2 - t1, duration(s, sd)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[100, 1000, 10000])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-ground", dest="ground", action="store_false", help="skip the table on the ground")
    args = parser.parse_args()
    print(
        f"{'robot':<8} {'grid':>6} {'mobman [s]':>11} {'coeffs':>8} {'solve':>8} "
        f"{'toppra [s]':>11} {'set-up':>8} {'param.':>8} {'toppra/mobman':>14} {'T mobman':>9} {'T toppra':>9}"
    )
    for name, file in (("paper", "paper.toml"), ("tiago", "tiago_arc.toml")):
        scenario = load_scenario(ROOT / "examples" / file)
        robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
        limits = urdf_limits(robot)
        for grid in args.grids:
            reps = args.repeat if grid < 10000 else 1
            whole, res = best(reps, retime, robot, path, grid=grid)
            s = res.s
            coeff_time, co = best(reps, path_coefficients, robot, path.sample(dense_points(s)))
            keep = np.flatnonzero(np.isfinite(limits.bounds))
            bound = limits.bounds[keep]
            a, b, c = (x[::DENSE][:, keep] for x in (co.a, co.b, co.c))
            lo, hi = np.tile(-bound, (len(s) - 1, 1)), np.tile(bound, (len(s) - 1, 1))
            xmax = res.speed_limit
            solve_time, _ = best(reps, solve_reachability, np.diff(s), a, b, c, lo, hi, xmax, 0.0, 0.0)
            runs = [toppra_parts(robot, path, s) for _ in range(reps)]
            setup, param = min(r[0] for r in runs), min(r[1] for r in runs)
            total = min(r[0] + r[1] for r in runs)
            print(
                f"{name:<8} {len(s):>6} {whole:>11.4f} {coeff_time:>8.4f} {solve_time:>8.4f} "
                f"{total:>11.4f} {setup:>8.4f} {param:>8.4f} {total / whole:>14.2f} "
                f"{res.duration:>9.5f} {runs[0][2]:>9.5f}",
                flush=True,
            )
    if args.ground:
        ground_table(args)
    jerk_table()


def ground_table(args: argparse.Namespace) -> None:
    print(f"\n{'on the ground':<14} {'grid':>6} {'mobman [s]':>11} {'toppra [s]':>11} {'toppra/mobman':>14} "
          f"{'T mobman':>9} {'T toppra':>9} {'T no ground':>12}")  # fmt: skip
    for name in ("paper", "tiago_dash"):
        scenario = load_scenario(ROOT / "examples" / f"{name}.toml")
        robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
        options = GroundOptions(scenario.mu, 0.02, 0.1)
        for grid in args.grids:
            if grid > 1000:
                continue  # toppra's Python callbacks: minutes
            reps = args.repeat
            whole, res = best(reps, retime, robot, path, grid=grid, ground=options)
            ref, duration = best(1, toppra_retime_ground, robot, path, res.s, res.ground_matrix)
            free = retime(robot, path, grid=grid).duration
            print(f"{name:<14} {len(res.s):>6} {whole:>11.4f} {ref:>11.4f} {ref / whole:>14.2f} "
                  f"{res.duration:>9.5f} {duration:>9.5f} {free:>12.5f}", flush=True)  # fmt: skip


def jerk_table() -> None:
    print(f"\n{'jerk-bounded':<14} {'jerk x':>7} {'[s]':>8} {'refined T':>10} {'uniform T':>10} {'optimum T':>10} "
          f"{'gain':>8}")  # fmt: skip
    for name in ("paper", "tiago_retime", "tiago_dash"):
        scenario = load_scenario(ROOT / "examples" / f"{name}.toml")
        for scale in (1.0, 8.0, 27.0):
            wall, run = best(1, run_retime, scenario, grid=300, jerk_bounded=True, jerk_scale=scale)
            jb, sc, opt = run.jerk, run.scaling, run.optimal_same_ends
            optimum = f"{opt.duration:>10.4f}" if opt is not None else f"{'-':>10}"
            print(f"{name:<14} {scale:>7g} {wall:>8.2f} {jb.duration:>10.4f} {sc.duration:>10.4f} {optimum} "
                  f"{100 * (1 - jb.duration / sc.duration) + 0.0:>7.2f}%", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
