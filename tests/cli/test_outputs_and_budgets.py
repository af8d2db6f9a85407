"""Outputs that would replace their inputs and unbounded work are refused before any work."""

from __future__ import annotations

import pytest

from mobman.cli import main
from tests.support.scenarios import EXAMPLES, example_scenario


def test_an_output_that_would_replace_its_input_is_refused_before_any_work(tmp_path, capsys):
    scenario = example_scenario(tmp_path, "paper.toml")
    out = tmp_path / "o"
    assert main(["torques", str(scenario), "--out", str(out)]) == 0
    before = sorted(p.name for p in out.iterdir())
    assert main(["simulate", str(out / "result.csv"), "--out", str(out)]) == 2
    assert "holds the input" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == before  # the input set is intact


def test_sweeps_and_retiming_refuse_unbounded_work(tmp_path, capsys):
    from mobman.errors import MobmanError
    from mobman.sweep.spec import load_sweep

    (tmp_path / "base.toml").write_text((EXAMPLES / "paper.toml").read_text())
    for vary, message in (
        ('"payload.mass" = { start = 0.0, stop = 5.0, num = 1000000000000 }', "more than the 1000000 cases"),
        (
            '"payload.mass" = { start = 0.0, stop = 5.0, num = 100000 }\n"time.dt" = { start = 0.01, stop = 0.02, '
            "num = 100000 }",
            "the grid has 10000000000 cases",
        ),
    ):
        (tmp_path / "s.toml").write_text(f'scenario = "base.toml"\nmode = "grid"\n[vary]\n{vary}\n')
        with pytest.raises(MobmanError, match=message):
            load_sweep(tmp_path / "s.toml")
    assert main(["retime", str(EXAMPLES / "paper.toml"), "--out", str(tmp_path / "r"), "--grid", "100000000"]) == 2
    assert "more than the 100000 a retiming may use" in capsys.readouterr().err  # its checks sample 10x as many
