"""mobman paper: the column contract, the summary, the slip warning, errors; the console script and smoke runs."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mobman.cli import main
from mobman.files.results import read_csv
from tests.support.cli_run import run, run_process

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

CONTRACT = (
    ["t"]
    + [f"{c}{s}" for c in ("x_F", "y_F", "phi", "theta_1", "theta_2") for s in ("", "_dot", "_ddot")]
    + ["theta_1_dddot", "theta_2_dddot", "theta_l_dot", "theta_r_dot", "tau_l", "tau_r", "tau_1", "tau_2"]
    + ["lambda", "residual", "x_E", "y_E"]
)


@pytest.fixture(scope="module")
def published(paper_run) -> tuple[Path, str, str]:
    """The session's one ``mobman paper`` run (conftest.py): its directory, stdout and stderr."""
    return paper_run


def test_writes_both_files_with_the_contract_columns(published):
    out, _, _ = published
    for name in ("soft_motion", "poly7"):
        with open(out / f"{name}.csv", newline="") as fh:
            header = next(csv.reader(fh))
        assert header[: len(CONTRACT)] == CONTRACT
        cols = read_csv(out / f"{name}.csv", tuple(CONTRACT))
        assert len(cols["t"]) == 351
        np.testing.assert_allclose(cols["t"], np.arange(351) * 0.01, atol=1e-12)
        np.testing.assert_allclose(cols["x_F"], 0.1 * cols["t"], atol=1e-12)
        np.testing.assert_allclose(cols["phi"], 0.15 * cols["t"] ** 2, atol=1e-12)
        np.testing.assert_allclose(cols["phi_ddot"], 0.3, atol=1e-12)
        assert cols["theta_1"][-1] == pytest.approx(0.5, abs=1e-12)
        assert cols["residual"][0] == pytest.approx(-0.1, abs=1e-12)


def test_soft_motion_file_is_time_optimal_then_at_rest(published):
    cols = read_csv(published[0] / "soft_motion.csv")
    after = cols["t"] >= 3.1748
    np.testing.assert_allclose(cols["theta_1"][after], 0.5, atol=1e-12)
    np.testing.assert_allclose(cols["theta_1_dot"][after], 0.0, atol=1e-12)
    assert cols["theta_1"][cols["t"] <= 3.17][-1] < 0.5


def test_poly7_file_has_the_boundary_jerks(published):
    cols = read_csv(published[0] / "poly7.csv")
    assert cols["theta_1_dddot"][0] == pytest.approx(0.5, abs=1e-10)
    assert cols["theta_2_dddot"][-1] == pytest.approx(0.5, abs=1e-10)


def test_prints_the_summary_and_the_slip_warning(published):
    _, stdout, stderr = published
    for label in ("tau_l", "tau_r", "tau_1", "tau_2", "peak", "RMS", "soft_motion", "poly7", "3.1748"):
        assert label in stdout
    assert "violates the no-slip constraint" in stderr
    assert "0.6478 m/s at t=3.50 s" in stderr
    assert "--platform feasible" in stderr


def test_output_files_get_ordinary_permissions(published):
    umask = os.umask(0)
    os.umask(umask)
    for name in ("soft_motion.csv", "poly7.csv", "summary.txt"):
        assert (published[0] / name).stat().st_mode & 0o777 == 0o666 & ~umask


def test_unwritable_output_is_one_line_and_writes_nothing(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    code = main(["paper", "--out", str(blocker / "sub")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "cannot write" in err and str(blocker) in err
    assert sorted(os.listdir(tmp_path)) == ["file"]


def test_write_failure_midway_leaves_no_partial_files(tmp_path, monkeypatch, capsys):
    """If the third file cannot be written, nothing of the set is left behind, and no staging either."""
    import mobman.files.output as output

    real = output._write_bytes
    calls = {"n": 0}

    def flaky(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            raise PermissionError(13, "Permission denied")
        return real(*args, **kwargs)

    monkeypatch.setattr(output, "_write_bytes", flaky)
    assert main(["paper", "--out", str(tmp_path / "out"), "--dt", "0.1"]) == 2
    assert "Permission denied" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("dt", ["0", "-0.01", "nan", "abc", "inf"])
def test_bad_time_step_is_refused(dt, tmp_path, capsys):
    proc = run(capsys, "paper", "--out", str(tmp_path / "o"), "--dt", dt)  # in-process: an exception fails the test
    assert proc.returncode == 2
    assert "--dt" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


def test_time_step_longer_than_the_study(tmp_path, capsys):
    assert main(["paper", "--out", str(tmp_path / "o"), "--dt", "10"]) == 2
    assert "dt=10.0 s is longer than the duration 3.5 s" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_console_script_is_installed():
    script = Path(sys.executable).parent / "mobman"
    proc = subprocess.run([str(script), "--help"], capture_output=True, text=True, check=False)
    assert proc.returncode == 0 and "paper" in proc.stdout


# One run of each subcommand in a fresh interpreter (python -m mobman): the entry point, the exit status and
# the commands' own imports, which the in-process tests above cannot see once other tests have imported them.
# mobman plan's and mobman torques' are in test_plan_cli.py and test_scenario.py.


@pytest.fixture(scope="module")
def smoke_paper(tmp_path_factory) -> tuple[Path, str, str]:
    out = tmp_path_factory.mktemp("smoke") / "paper"
    proc = run_process(["paper", "--platform", "feasible", "--dt", "0.05", "--out", str(out)])
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout, proc.stderr


def test_smoke_paper_in_a_fresh_process_feasible_platform_has_no_slip(smoke_paper):
    out, stdout, stderr = smoke_paper
    assert stderr == ""  # the feasible platform motion does not slip: no warning
    assert "feasible platform motion, dt=0.05 s, 71 samples" in stdout and "3.1748" in stdout
    assert f"wrote 15 files to {out}/" in stdout and len(list(out.iterdir())) == 16  # and the .mobman-output mark
    assert not list(out.glob("*.svg"))  # PNG only unless --svg
    for name in ("soft_motion", "poly7"):
        cols = read_csv(out / f"{name}.csv", tuple(CONTRACT))
        assert len(cols["t"]) == 71
        assert np.max(np.abs(cols["residual"])) < 1e-9


def test_smoke_view_in_a_fresh_process(smoke_paper):
    page = smoke_paper[0].parent / "poly7.html"
    proc = run_process(["view", str(smoke_paper[0] / "poly7.csv"), "--out", str(page)])
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == f"wrote {page}\n" and proc.stderr == ""
    assert page.stat().st_size > 500_000  # three.js inlined


def test_smoke_simulate_in_a_fresh_process(smoke_paper):
    out = smoke_paper[0].parent / "sim"
    proc = run_process(["simulate", str(smoke_paper[0] / "poly7.csv"), "--out", str(out), "--rtol", "1e-6"])
    assert proc.returncode == 0, proc.stderr
    assert "simulated 3.5 s of " in proc.stdout and "(71 samples" in proc.stdout and proc.stderr == ""
    assert len(read_csv(out / "simulated.csv", ("t", "x_F"))["t"]) == 71


def test_smoke_info_in_a_fresh_process():
    proc = run_process(["info", "paper"])
    assert proc.returncode == 0, proc.stderr
    assert "wheel_left_joint" in proc.stdout and "joint_2" in proc.stdout and proc.stderr == ""


def test_smoke_sweep_in_a_fresh_process(tmp_path):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'scenario = "{EXAMPLES / "paper.toml"}"\n[vary]\n"payload.mass" = [0.0, 1.0]\n')
    proc = run_process(["sweep", str(sweep), "--out", str(tmp_path / "o"), "--workers", "1", "--no-figures"])
    assert proc.returncode == 0, proc.stderr
    assert "mobman sweep: 2 cases, computed 2" in proc.stdout and "feasible 2 of 2" in proc.stdout
    assert (tmp_path / "o" / "sweep.parquet").stat().st_size > 0
