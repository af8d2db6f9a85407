"""A sweep on a mecanum base: each row's ok is ``mobman torques --strict``'s verdict, a tip and a slide included."""

from __future__ import annotations

from mobman.cli import main
from mobman.sweep.run import run_sweep
from mobman.sweep.spec import sweep_from_data
from tests.support import base_urdfs as bu
from tests.support.urdfs import write

G = 9.81


def _scenario(tmp_path, mu: float) -> str:  # type: ignore[no-untyped-def]
    """A tall mecanum robot sliding 0.6 m to the left by a soft motion (its acceleration ``amax`` swept)."""
    write(tmp_path, bu.mecanum_urdf(bu.Base(arm=False, body_com_z=0.6, wheel_mass=0.5)), "mecanum.urdf")
    text = f"""robot = "mecanum.urdf"
base = "mecanum"
[roller_angles]
wheel_front_left_joint = 45.0
wheel_rear_right_joint = 45.0
wheel_front_right_joint = -45.0
wheel_rear_left_joint = -45.0
[time]
duration = 2.0
dt = 0.01
[platform]
type = "holonomic"
x = {{ type = "poly5", start = [0.0], goal = [0.0] }}
y = {{ type = "soft_motion", start = 0.0, goal = 0.6, jmax = 200.0, amax = 1.0, vmax = 1.5 }}
phi = {{ type = "poly5", start = [0.0], goal = [0.0] }}
[ground]
mu = {mu!r}
[outputs]
figures = false
animation = false
"""
    path = tmp_path / f"mecanum_{mu:g}.toml"
    path.write_text(text)
    return str(path)


def test_mecanum_sweep_rows_agree_with_strict_through_a_tip_and_a_slide(tmp_path, capsys):
    """amax 1 m/s^2 passes; 3 m/s^2 stays upright (below g track / (2 h) = 4.0 m/s^2 for this robot) but the
    unloaded left wheels slide (a 45-degree roller pushes sqrt(2) times its share of M a: 34 N against
    mu N = 16 N); 6 m/s^2 tips. Every row says what --strict says, case by case, with the same reason."""
    scenario = _scenario(tmp_path, 0.8)
    speeds = (1.0, 3.0, 6.0)
    sweep = sweep_from_data({"scenario": scenario, "mode": "grid", "vary": {"platform.y.amax": list(speeds)}},
                            tmp_path, "mecanum")  # fmt: skip
    rows = run_sweep(sweep, tmp_path / "sweep").table.to_pylist()
    text = open(scenario).read()
    for row, amax in zip(rows, speeds):
        case = tmp_path / f"case_{amax:g}.toml"
        case.write_text(text.replace("amax = 1.0", f"amax = {amax!r}"))
        code = main(["torques", str(case), "--strict", "--out", str(tmp_path / f"out_{amax:g}")])
        err = capsys.readouterr().err
        assert row["ok"] is (code == 0), (row, err)
        if not row["ok"]:
            reason = err.strip().splitlines()[-1].removeprefix("mobman: error: ").split(" (--strict)")[0]
            assert reason in row["error"], (row["error"], reason)
    ok, slides, tips = rows
    assert ok["ok"] and ok["status"] == "ok" and ok["error"] is None
    assert not slides["ok"] and "slides" in slides["error"] and "tips" not in slides["error"]
    assert not tips["ok"] and "the robot tips" in tips["error"]
