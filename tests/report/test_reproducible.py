"""The same scenario gives the same files, byte for byte: figures (no date, fixed SVG ids), animation page
(numbered instead of random meshcat uuids), result and sidecar."""

from __future__ import annotations

from pathlib import Path

from mobman import cli
from tests.support.scenarios import UNICYCLE_ARC as SCENARIO


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_two_runs_write_identical_files(tmp_path, capsys):
    (tmp_path / "s.toml").write_text(SCENARIO)
    for out in ("a", "b"):
        assert cli.main(["torques", str(tmp_path / "s.toml"), "--svg", "--out", str(tmp_path / out)]) == 0
    capsys.readouterr()
    first, second = _files(tmp_path / "a"), _files(tmp_path / "b")
    assert {"animation.html", "torques.svg", "torques.png", "result.csv", "result.json"} <= set(first)
    assert first.keys() == second.keys()
    assert [name for name in first if first[name] != second[name]] == []


def test_svg_only_on_request(tmp_path, capsys):
    """PNG figures by default, nothing linking an SVG; SVG too with [outputs] svg = true (as --svg)."""
    (tmp_path / "png.toml").write_text(SCENARIO)
    (tmp_path / "svg.toml").write_text(SCENARIO + "\n[outputs]\nsvg = true\n")
    (tmp_path / "bad.toml").write_text(SCENARIO + "\n[outputs]\nsvg = 1\n")
    for name in ("png", "svg"):
        assert cli.main(["torques", str(tmp_path / f"{name}.toml"), "--out", str(tmp_path / name)]) == 0
    assert cli.main(["torques", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "bad")]) != 0
    assert "outputs.svg must be true or false, got 1" in capsys.readouterr().err
    plain, both = _files(tmp_path / "png"), _files(tmp_path / "svg")
    assert "torques.png" in plain and not [n for n in plain if n.endswith(".svg")]
    assert b".svg" not in plain["index.html"]
    assert {f"{n[:-4]}.svg" for n in both if n.endswith(".png")} == {n for n in both if n.endswith(".svg")}
    assert b'<a href="torques.svg">SVG</a>' in both["index.html"]
    assert both["torques.svg"].lstrip().startswith(b"<?xml")
    assert not (tmp_path / "bad").exists()
