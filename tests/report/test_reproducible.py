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
        assert cli.main(["torques", str(tmp_path / "s.toml"), "--out", str(tmp_path / out)]) == 0
    capsys.readouterr()
    first, second = _files(tmp_path / "a"), _files(tmp_path / "b")
    assert {"animation.html", "torques.svg", "torques.png", "result.csv", "result.json"} <= set(first)
    assert first.keys() == second.keys()
    assert [name for name in first if first[name] != second[name]] == []
