"""Robot loading: wall-clock time of load_robot against what it used to cost, each in a fresh interpreter.

Baseline (the former path, measured in the same run): import yourdfpy (which imports trimesh), parse TIAGo's URDF
with it, and let example-robot-data's loader find the file (it builds the whole robot, meshes included).
mobman now reads the URDF with xml.etree, takes the file's path from the loader's class attributes, and imports
trimesh only for a wheel whose radius must come from a mesh. Each figure is the median of REPEATS fresh processes.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
from pathlib import Path

REPEATS = 5
ROOT = Path(__file__).resolve().parent.parent

# shared imports, not timed
PRELUDE = "import time, io, pinocchio, numpy, scipy.integrate; import mobman.dynamics.inverse\n"
MOBMAN = """
t = time.perf_counter()
from mobman.robot.robot import load_robot
robot = load_robot("tiago_no_hand")
print(time.perf_counter() - t)
"""
BASELINE = """
t = time.perf_counter()
import example_robot_data, yourdfpy
path = example_robot_data.load("tiago_no_hand").urdf
yourdfpy.URDF.load(path, load_meshes=False, build_scene_graph=False, build_collision_scene_graph=False)
print(time.perf_counter() - t)
"""


def _median(code: str) -> float:
    times = []
    for _ in range(REPEATS):
        out = subprocess.run([sys.executable, "-c", PRELUDE + code], capture_output=True, text=True, check=True,
                             cwd=ROOT, env={"PYTHONPATH": str(ROOT), "PATH": ""})  # fmt: skip
        times.append(float(out.stdout.strip().splitlines()[-1]))
    return statistics.median(times)


def main() -> None:
    baseline, now = _median(BASELINE), _median(MOBMAN)
    print(f"TIAGo (no hand), median of {REPEATS} fresh processes, after numpy/pinocchio/scipy are imported:")
    print(f"  former path (yourdfpy + trimesh import, parse, example_robot_data.load): {baseline * 1e3:8.1f} ms")
    print(f"  load_robot('tiago_no_hand') now:                                         {now * 1e3:8.1f} ms")
    print(f"  ratio: {baseline / now:.1f}x faster")


if __name__ == "__main__":
    main()
