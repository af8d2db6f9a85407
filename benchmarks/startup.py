"""Start-up: wall-clock time of ``mobman --help``, ``mobman plan ...`` and ``import mobman``, each in a fresh process.

Baselines in the same run: a bare ``python -c pass`` and ``python -c "import numpy"`` (what any mobman command
pays at least). The commands take turns, REPEATS rounds, so that a load on the machine falls on all of them alike;
each figure is the median of its rounds (the minimum beside it). The goal (issue 10) is GOAL_S for both commands.
Then ``python -X importtime`` shows what ``mobman plan`` still imports: the top-level imports by their
cumulative time, and each other package that a mobman module imports, so a regression names its module.

    python benchmarks/startup.py [--repeats N]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOAL_S = 0.5
REPEATS = 9
PLAN_ARGS = ["plan", "--start", "0", "--goal", "1", "--jmax", "1", "--amax", "1", "--vmax", "1"]
TOP_IMPORTS = 8
HEAVY_S = 0.005  # [s]


def _mobman() -> list[str]:
    """The console script beside this interpreter (what a user runs), else ``python -m mobman``."""
    script = Path(sys.executable).parent / "mobman"
    return [str(script)] if script.exists() else [sys.executable, "-m", "mobman"]


def _commands() -> dict[str, list[str]]:
    return {
        "python -c pass": [sys.executable, "-c", "pass"],
        'python -c "import numpy"': [sys.executable, "-c", "import numpy"],
        'python -c "import mobman"': [sys.executable, "-c", "import mobman"],
        "mobman --help": [*_mobman(), "--help"],
        "mobman plan ...": [*_mobman(), *PLAN_ARGS],
    }


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(ROOT)  # this checkout's mobman, whatever is installed
    return env


def _wall(cmd: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=ROOT)
    return time.perf_counter() - start


def import_profile(env: dict[str, str]) -> list[tuple[float, str, str]]:
    """``python -X importtime -m mobman plan ...``: (cumulative [s], module, importer) per import, largest first.

    The importer is the module whose import statement loaded it ("" at the top level).
    """
    proc = subprocess.run([sys.executable, "-X", "importtime", "-m", "mobman", *PLAN_ARGS], capture_output=True,
                          text=True, check=True, env=env, cwd=ROOT)  # fmt: skip
    rows: list[tuple[float, str, str]] = []
    pending: dict[int, list[tuple[float, str]]] = {}  # importtime prints a module after its children: these await it
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cumulative, field = line[len("import time:") :].split("|")
        name = field.strip()
        depth = (len(field) - len(field.lstrip()) - 1) // 2
        for child_seconds, child in pending.pop(depth + 1, []):
            rows.append((child_seconds, child, name))
        pending.setdefault(depth, []).append((int(cumulative) * 1e-6, name))
    rows += [(seconds, name, "") for seconds, name in pending.get(0, [])]
    return sorted(rows, reverse=True)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=REPEATS, help=f"rounds (default {REPEATS})")
    repeats = parser.parse_args(argv).repeats
    env, commands = _env(), _commands()
    for cmd in commands.values():  # warm the file cache and the .pyc files once, untimed
        _wall(cmd, env)
    times: dict[str, list[float]] = {name: [] for name in commands}
    for _ in range(repeats):
        for name, cmd in commands.items():
            times[name].append(_wall(cmd, env))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"start-up wall time, median (min) of {repeats} fresh processes; load average {load:.2f} on "
          f"{os.cpu_count()} CPUs; goal {GOAL_S} s for the two mobman commands")  # fmt: skip
    bare = statistics.median(times["python -c pass"])
    for name, values in times.items():
        median = statistics.median(values)
        verdict = ""
        if name.startswith("mobman"):
            verdict = "  meets the goal" if median < GOAL_S else f"  MISSES the goal by {median - GOAL_S:.3f} s"
        print(f"  {name:28s} {median:7.3f} s ({min(values):.3f})  {median / bare:5.1f}x python -c pass{verdict}")
    profile = import_profile(env)
    print(f"\nwhat `mobman {' '.join(PLAN_ARGS)}` imports, one run, cumulative:")
    print("  at the top level:")
    for seconds, module, _ in [row for row in profile if not row[2]][:TOP_IMPORTS]:
        print(f"  {seconds * 1e3:8.1f} ms  {module}")
    print(f"  other packages imported by mobman modules (over {HEAVY_S * 1e3:g} ms):")
    for seconds, module, importer in profile:
        if importer.startswith("mobman") and not module.startswith("mobman") and seconds > HEAVY_S:
            print(f"  {seconds * 1e3:8.1f} ms  {module:24s} by {importer}")


if __name__ == "__main__":
    main(sys.argv[1:])
