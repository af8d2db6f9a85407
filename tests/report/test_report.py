"""Figures, index.html and mobman view: content, escaping, errors."""

from __future__ import annotations

import dataclasses
import io
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from mobman.cli import main
from mobman.paper.pages import FIGURES, index_html
from mobman.paper.study import run_paper_study

MIN_PNG_BYTES = 10_000
MIN_INK_FRACTION = 0.01  # share of non-white pixels in a figure


@pytest.fixture(scope="module")
def paper_dir(paper_run) -> Path:
    """The directory of the session's one ``mobman paper`` run (conftest.py)."""
    return paper_run[0]


def test_every_figure_is_written_with_content(paper_dir):
    for name, _ in FIGURES:
        png = (paper_dir / f"{name}.png").read_bytes()
        assert len(png) > MIN_PNG_BYTES, name
        pixels = mpimg.imread(io.BytesIO(png), format="png")[..., :3]
        ink = np.mean(np.any(pixels < 0.9, axis=-1))
        assert ink > MIN_INK_FRACTION, f"{name} is nearly blank ({ink:.4f} ink)"
        svg = (paper_dir / f"{name}.svg").read_text(encoding="utf-8")
        assert svg.lstrip().startswith("<?xml") and "<svg" in svg and len(svg) > 20_000


def test_figures_have_labelled_axes_with_units(paper_dir):
    for name in ("fig2_soft_motion", "fig4_joint1_torque", "platform_path", "constraint_residual"):
        svg = (paper_dir / f"{name}.svg").read_text(encoding="utf-8")
        assert "time [s]" in svg or "x [m]" in svg, name
    assert "torque [N m]" in (paper_dir / "fig6_right_wheel_torque.svg").read_text(encoding="utf-8")


def test_index_links_everything_and_needs_no_network(paper_dir):
    page = (paper_dir / "index.html").read_text(encoding="utf-8")
    for name, _ in FIGURES:
        assert f'src="{name}.png"' in page and f'href="{name}.svg"' in page  # the session's run has --svg
    assert 'src="animation.html"' in page
    assert "violates the no-slip" in page and "0.6478" in page
    assert "http://" not in page and "https://" not in page
    anim = (paper_dir / "animation.html").read_text(encoding="utf-8")
    assert "<script src=" not in anim.replace(" ", "") and len(anim) > 500_000  # three.js is inlined


def test_index_escapes_names():
    study = run_paper_study(dt=0.1, platform="feasible")
    evil = dataclasses.replace(study, platform="<script>alert(1)</script>")
    page = index_html(evil, {"<b>x</b>": study})
    assert "<script>alert(1)</script>" not in page and "&lt;script&gt;" in page
    assert "<b>x</b>" not in page and "&lt;b&gt;x&lt;/b&gt;" in page


def test_view_writes_an_animation_of_a_result(paper_dir, tmp_path):
    out = tmp_path / "view.html"
    assert main(["view", str(paper_dir / "poly7.csv"), "--out", str(out)]) == 0
    assert out.stat().st_size > 500_000


def test_view_integrates_wheel_rates_when_angles_are_missing(paper_dir, tmp_path):
    lines = (paper_dir / "poly7.csv").read_text().splitlines()
    header = lines[0].split(",")
    keep = [i for i, name in enumerate(header) if name not in ("theta_l", "theta_r")]
    text = "\n".join(",".join(row.split(",")[i] for i in keep) for row in lines) + "\n"
    src = tmp_path / "no_angles.csv"
    src.write_text(text)
    (tmp_path / "no_angles.json").write_text((paper_dir / "poly7.json").read_text())
    assert main(["view", str(src), "--out", str(tmp_path / "v.html")]) == 0


@pytest.mark.parametrize(
    "content, message",
    [
        ("t,x_F\n0,0\n", "lacks the column(s) y_F, phi, theta_1, theta_2"),
        ("t,x_F,y_F,phi,theta_1,theta_2,theta_l,theta_r\n0,0,0,0,0,0,0,0\n0,0,0,0,0,0,0,0\n", "increase strictly"),
        ("t,x_F,y_F,phi,theta_1,theta_2,theta_l,theta_r\n0,0,0,0,0,0,0,0\n1,nan,0,0,0,0,0,0\n", "x_F is not finite"),
        ("t,x_F,y_F,phi,theta_1,theta_2\n0,0,0,0,0,0\n1,0,0,0,0,0\n", "neither wheel angles"),
        ("t,x_F,y_F,phi,theta_1,theta_2\n0,0,0,0,zero,0\n", "could not convert"),
        ("", "is empty"),
    ],
)
def test_view_bad_files_fail_cleanly(tmp_path, content, message, capsys):
    src = tmp_path / "bad.csv"
    src.write_text(content)
    out = tmp_path / "out.html"
    assert main(["view", str(src), "--out", str(out), "--robot", "paper"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert not out.exists()


def test_view_missing_file_and_missing_sidecar(tmp_path, paper_dir, capsys):
    assert main(["view", str(tmp_path / "nope.csv"), "--out", str(tmp_path / "o.html")]) == 2
    err = capsys.readouterr().err
    assert "cannot read" in err and "it does not exist" in err
    (tmp_path / "copy.csv").write_text((paper_dir / "poly7.csv").read_text())
    assert main(["view", str(tmp_path / "copy.csv"), "--out", str(tmp_path / "o.html")]) == 2
    assert "has no sidecar copy.json naming its robot; give the robot with --robot" in capsys.readouterr().err
    assert main(["view", str(tmp_path / "copy.csv"), "--out", str(tmp_path / "o.html"), "--robot", "paper"]) == 0


def _meshcat_servers() -> int:
    count = 0
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if b"meshcat" in (entry / "cmdline").read_bytes():
                    count += 1
            except OSError:
                continue
    return count


def test_no_meshcat_server_is_left_running(paper_dir, tmp_path):
    before = _meshcat_servers()
    assert main(["view", str(paper_dir / "poly7.csv"), "--out", str(tmp_path / "v.html")]) == 0
    assert _meshcat_servers() == before
