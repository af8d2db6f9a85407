"""Issue 15: a fuzz test through the whole pipeline (scenario file, torques, writing, the CLI).

Hypothesis writes scenario files, valid and broken (odd numbers, NaN and
infinities, huge and tiny values, wrong types, unknown keys and types,
missing tables, cut or garbled text), and runs ``mobman torques FILE --out
DIR`` in-process. Every run must end in one of two ways: exit 0 with a
complete output set whose result.csv values are all finite, or exit 2 with
exactly one stderr line; never another status, never an exception escaping,
never a traceback or a numpy warning, never a staging directory left behind.
``--max-samples`` keeps each run small (it is part of what is exercised).
"""

from __future__ import annotations

import json
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mobman.cli import main
from mobman.files import output
from mobman.files.results import read_csv

MAX_SAMPLES = 400
"""Budget of time samples (and animation frames) per fuzzed run."""
WRITTEN = {output.MARKER, "result.csv", "result.json", "summary.txt", "index.html"}
"""Files every successful run writes (figures and the animation as the scenario asks)."""

numbers = st.one_of(
    st.floats(min_value=-10, max_value=10),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, 5e-324, 1e9, -1e9, 1e9 + 1, 1e200, 0.01, 0.5, 1.0, 2.0]),
    st.integers(min_value=-(10**30), max_value=10**30),
)
values = st.one_of(numbers, st.booleans(), st.text(max_size=8), st.lists(numbers, max_size=3))
coefficients = st.one_of(st.lists(numbers, min_size=0, max_size=5), values)
names = st.sampled_from(["joint_1", "joint_2", "joint_3", "wheel_left_joint"])
PLATFORM_KEYS = {
    "polynomial": ["x", "y", "phi"],
    "unicycle": ["speed", "turn_rate", "heading", "start"],
    "path": ["x", "y", "phi0"],
    "waypoints": ["points", "phi0"],
    "teleport": ["x"],
}
JOINT_KEYS = {
    "soft_motion": ["start", "goal", "jmax", "amax", "vmax", "v0", "a0", "vf", "af"],
    "poly7": ["start", "goal", "t0", "tf"],
    "poly5": ["start", "goal", "t0", "tf"],
    "poly3": ["start", "goal"],
    "hold": ["value"],
    "csv": ["file", "column"],
    "spline": ["value"],
}


def toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)  # repr gives inf, -inf, 1e+300...
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(value)


@st.composite
def joint(draw: st.DrawFn, sane: bool) -> dict[str, object]:
    kinds = ["soft_motion", "poly7", "poly5", "hold", "csv"] if sane else sorted(JOINT_KEYS)
    kind = draw(st.sampled_from(kinds))
    spec: dict[str, object] = {"type": kind}
    if kind == "soft_motion":  # plannable: small positive limits
        spec.update(goal=draw(st.floats(-2, 2)), jmax=draw(st.floats(0.1, 5)), amax=draw(st.floats(0.1, 5)),
                    vmax=draw(st.floats(0.1, 5)))  # fmt: skip
    if sane:
        if kind in ("poly7", "poly5"):
            spec.update(start=draw(st.lists(st.floats(-1, 1), min_size=1, max_size=3)),
                        goal=draw(st.lists(st.floats(-1, 1), min_size=1, max_size=3)))  # fmt: skip
        elif kind == "hold":
            spec["value"] = draw(st.floats(-3, 3))
        elif kind == "csv":
            spec["file"] = "good.csv"
        return spec
    for key in draw(st.lists(st.sampled_from([*JOINT_KEYS[kind], "speed"]), max_size=3, unique=True)):
        if kind in ("poly7", "poly5", "poly3") and key in ("start", "goal"):
            spec[key] = draw(st.one_of(st.lists(numbers, min_size=1, max_size=4), values))
        elif key == "file":
            spec[key] = draw(st.sampled_from(["missing.csv", "bad.csv", "good.csv", ""]))
        else:
            spec[key] = draw(values)
    return spec


@st.composite
def scenario_text(draw: st.DrawFn) -> str:
    sane = draw(st.booleans())  # a well-formed scenario (that may still fail: slip, limits...) or a wild one
    lines = []
    if not sane and draw(st.booleans()):
        lines.append(f"robot = {toml_value(draw(st.sampled_from(['paper', 'nobody', 'r.urdf', ''])))}")
    if sane or draw(st.integers(0, 9)):
        if sane:
            duration = draw(st.floats(0.05, 3.0))
            lines += ["[time]", f"duration = {toml_value(duration)}"]
            lines.append(f"dt = {toml_value(draw(st.floats(max(0.005, duration / 300), 0.2)))}")
        else:
            lines += ["[time]", f"duration = {toml_value(draw(st.one_of(st.floats(0.05, 3.0), numbers, values)))}"]
            if draw(st.booleans()):
                lines.append(f"dt = {toml_value(draw(st.one_of(st.floats(0.005, 0.2), numbers)))}")
    if draw(st.booleans()):
        kind = draw(st.sampled_from(sorted(set(PLATFORM_KEYS) - {"teleport", "waypoints"} if sane else PLATFORM_KEYS)))
        lines += ["[platform]", f'type = "{kind}"']
        for key in draw(st.lists(st.sampled_from(PLATFORM_KEYS[kind]), max_size=3, unique=True)):
            value: object
            if key == "points":
                value = draw(st.lists(st.lists(numbers, min_size=3, max_size=3), max_size=4))
            elif sane and key == "start":
                value = draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3))
            elif sane and key == "phi0":
                value = draw(st.floats(-3, 3))
            elif sane:
                value = draw(st.lists(st.floats(-0.3, 0.3), min_size=1, max_size=3))
            else:
                value = draw(st.one_of(st.lists(st.floats(-1, 1), min_size=1, max_size=4), coefficients))
            if not (sane and key == "heading" and "turn_rate" in "".join(lines)):
                lines.append(f"{key} = {toml_value(value)}")
    joint_names = st.sampled_from(["joint_1", "joint_2"]) if sane else names
    for name in draw(st.lists(joint_names, max_size=2, unique=True)):
        lines.append(f"[joints.{name}]")
        lines += [f"{k} = {toml_value(v)}" for k, v in draw(joint(sane)).items()]
    lines += ["[outputs]", "figures = false", f"animation = {toml_value(draw(st.booleans()))}"]
    if not sane and draw(st.integers(0, 3)) == 0:
        lines.insert(
            draw(st.integers(0, len(lines))), draw(st.sampled_from(["[time]", "x = ", "[[joints]]", "tiem = 1"]))
        )
    text = "\n".join(lines) + "\n"
    if not sane and draw(st.integers(0, 4)) == 0:  # cut or garbled
        text = text[: draw(st.integers(0, len(text)))] + draw(st.sampled_from(["", "\x00", "\udcff", "]]", '"']))
    return text


def _run(text: str, capfd) -> tuple[int, str, Path, Path]:  # type: ignore[no-untyped-def]
    d = Path(tempfile.mkdtemp(prefix="fuzz-"))
    (d / "good.csv").write_text("t,joint_1\n" + "".join(f"{i / 10},{math.sin(i / 10)}\n" for i in range(40)))
    (d / "bad.csv").write_bytes(b"t,joint_1\n0,\xff\n")
    (d / "s.toml").write_bytes(text.encode("utf-8", errors="surrogateescape"))
    capfd.readouterr()
    code = main(["torques", str(d / "s.toml"), "--out", str(d / "out"), "--max-samples", str(MAX_SAMPLES)])
    return code, capfd.readouterr().err, d, d / "out"


OUTCOMES: dict[int, int] = {}


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=scenario_text())
def _fuzz(text: str, capfd) -> None:  # type: ignore[no-untyped-def]
    code, err, d, out = _run(text, capfd)
    try:
        _check(code, err, d, out)
    finally:
        shutil.rmtree(d, ignore_errors=True)
    OUTCOMES[code] = OUTCOMES.get(code, 0) + 1


def _check(code: int, err: str, d: Path, out: Path) -> None:
    lines = err.splitlines()
    assert "Traceback" not in err and "Warning:" not in err, err
    assert not [p.name for p in d.iterdir() if output._STAGING in p.name or p.name.startswith(".out.")]
    if code == 2:
        assert len(lines) == 1 and lines[0].startswith("mobman") and ": error: " in lines[0], err
        assert not out.exists()
        return
    assert code == 0, err
    assert all(line.startswith("warning: ") for line in lines), err
    files = {p.name for p in out.iterdir()}
    assert WRITTEN <= files, files
    for name, column in read_csv(out / "result.csv").items():
        assert np.all(np.isfinite(column)), name


def test_torques_on_any_scenario_writes_a_finite_set_or_says_one_line(capfd) -> None:  # type: ignore[no-untyped-def]
    OUTCOMES.clear()
    _fuzz(capfd=capfd)
    assert set(OUTCOMES) == {0, 2} and min(OUTCOMES.values()) >= 5, OUTCOMES  # both outcomes are exercised
