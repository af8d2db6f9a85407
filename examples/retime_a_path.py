"""The fastest time law along TIAGo's path that its motors allow (TOPP-RA over the URDF's limits).

    python examples/retime_a_path.py

The path is examples/tiago_retime.toml's motion; only the timing changes. The result is compared with
the scenario's own timing and with the jerk-bounded uniform scaling (the same motion played faster).
"""

from __future__ import annotations

from pathlib import Path

from mobman import load_scenario
from mobman.retime import GeometricPath, retime, scale_uniformly

scenario = load_scenario(Path(__file__).resolve().parent / "tiago_retime.toml")
path = GeometricPath.of_scenario(scenario)
fastest = retime(scenario.robot, path, grid=400, margin=0.9)
uniform = scale_uniformly(scenario.robot, path, margin=0.9)
print(f"scenario timing:          {fastest.path_duration:.3f} s")
print(f"time-optimal retiming:    {fastest.duration:.3f} s (limits at 90 %)")
print(f"uniform scaling:          {uniform.duration:.3f} s (the soft-motion shape kept)")
for segment in fastest.segments:
    print(f"  t in [{segment.t_start:.2f}, {segment.t_end:.2f}] s: {segment.kind} of {segment.name}")
