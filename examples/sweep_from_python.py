"""A small design sweep from Python: TIAGo's arc with payloads of 0 to 4 kg, into one table.

    python examples/sweep_from_python.py [OUT_DIR]

The same sweep as a file is `mobman sweep SWEEP.toml --out DIR`; here it is built as tables and run in this
process (one worker). The table has one row per case: the varied values, peak efforts, verdicts.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from mobman.sweep.report import write_sweep
from mobman.sweep.run import SweepOptions, run_sweep
from mobman.sweep.spec import sweep_from_data

examples = Path(__file__).resolve().parent
spec = {"scenario": "tiago_arc.toml", "mode": "grid", "vary": {"payload.mass": [0.0, 2.0, 4.0]}}
sweep = sweep_from_data(spec, examples, "sweep_from_python.py")
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()) / "payload-sweep"
run = run_sweep(sweep, out, SweepOptions(workers=1, progress=False))
write_sweep(run, out, figures=False)
table = run.table.to_pydict()
columns = ["peak_effort_arm_2_joint", "peak_effort_arm_4_joint", "peak_effort_torso_lift_joint"]
print("payload.mass [kg]", *columns, "status", sep="  ")
for i in range(run.table.num_rows):
    values = (f"{table[c][i]:.2f}" for c in columns)
    print(f"{table['payload.mass'][i]:>17}", *values, table["status"][i], table["error"][i] or "", sep="  ")
print(f"{run.computed} cases computed; the table and its summary are in {out}")
