"""A retimed motion is a motion: simulate replays it with tracking."""

from __future__ import annotations

import numpy as np

from mobman.cli import main
from mobman.files.results import read_csv
from tests.support.scenarios import example_scenario


def test_a_retimed_motion_is_replayed_by_simulate_with_tracking(tmp_path):
    scenario = example_scenario(tmp_path, "paper.toml")
    # sampled every 2 ms: the retimed law on the ground brakes at its friction limit, and a replay interpolates
    # the written samples, so at the example's 10 ms it deviates 6e-3 rad (9e-5 rad at 2 ms) from the plan
    scenario.write_text(scenario.read_text().replace("dt = 0.01", "dt = 0.002"))
    assert main(["retime", str(scenario), "--out", str(tmp_path / "r"), "--grid", "200"]) == 0
    assert (tmp_path / "r" / "result.json").exists()
    # --rtol 1e-6: the integration error stays far below the 1e-3 checked (the deviation, 1.20e-4, is the same
    # to three digits at 1e-8 and at the default 1e-10), at 55 % of 1e-8's CPU time; --max-seconds: a hang guard
    # (130 s wall at load 15 here)
    assert main(["simulate", str(tmp_path / "r" / "result.csv"), "--out", str(tmp_path / "sim"), "--track",
                 "400", "40", "--rtol", "1e-6", "--max-seconds", "1200"]) == 0  # fmt: skip
    sim = read_csv(tmp_path / "sim" / "simulated.csv", ("dev_theta_1",))
    assert max(np.max(np.abs(v)) for k, v in sim.items() if k.startswith("dev_")) < 1e-3
