"""A sweep row refused by the sample budget names --max-samples, and --resume computes it under a new one."""

from __future__ import annotations

import shutil
from pathlib import Path

import pyarrow.parquet as pq

from tests.support.cli_run import run

ROOT = Path(__file__).resolve().parents[2]


EXAMPLES = ROOT / "examples"


PAPER_DURATION = 3.5  # [s]: examples/paper.toml's time.duration


def _dt_sweep(tmp_path: Path, dts: list[float]) -> Path:
    shutil.copy(EXAMPLES / "paper.toml", tmp_path / "paper.toml")
    sweep = tmp_path / "dt.toml"
    sweep.write_text(f'scenario = "paper.toml"\nmode = "grid"\n[vary]\n"time.dt" = {dts}\n')
    return sweep


def test_a_sweep_row_refused_by_the_sample_budget_is_computed_with_max_samples(tmp_path, capsys):
    sweep, out = _dt_sweep(tmp_path, [0.5, 0.01]), tmp_path / "out"
    samples = round(PAPER_DURATION / 0.01) + 1  # 0, dt, ..., duration
    common = ["sweep", str(sweep), "--out", str(out), "--workers", "1", "--no-figures"]
    first = run(capsys, *common, "--max-samples", str(samples - 1))
    assert first.returncode == 0, first.stderr
    errors = pq.read_table(out / "sweep.parquet").column("error").to_pylist()
    assert errors[0] is None
    assert f"needs {samples} time samples, more than the limit of {samples - 1}" in errors[1]
    assert "raise it with --max-samples" in errors[1]  # an option of the command that wrote the row
    again = run(capsys, *common, "--max-samples", str(samples), "--resume", "--keep", "1")
    assert again.returncode == 0, again.stderr
    assert "computed 1 (1 from an earlier run)" in again.stdout  # the refused row, under the new budget
    table = pq.read_table(out / "sweep.parquet")
    assert table.column("status").to_pylist() == ["ok", "ok"]
    assert len((out / "cases" / "1" / "result.csv").read_text().splitlines()) == samples + 1  # header + rows
