"""The animation and the page in real headless Chromium (Debian's, installed by .ci/run).

Playwright drives /usr/bin/chromium (its own browser download is never
used). Console errors and page errors fail the tests.
"""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from playwright.sync_api import sync_playwright

from mobman.cli import main

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
# Colours of the robot's URDF materials that the sky and the grid never show (link 1 orange,
# hubs yellow), 0..1 RGB. (Link 2's blue is left out: the sky's gradient passes through it.)
ROBOT_COLOURS = {"link_orange": (0.95, 0.45, 0.1), "hub_yellow": (0.95, 0.75, 0.1)}
COLOUR_TOL = 0.2
MIN_ROBOT_PIXELS = 200
MIN_FRAME_DIFFERENCE = 0.002  # share of pixels that change between the two animation times


@pytest.fixture(scope="module")
def paper_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("paper")
    assert main(["paper", "--out", str(out), "--platform", "feasible"]) == 0
    return out


@pytest.fixture(scope="module")
def browser():
    assert Path(CHROMIUM).exists(), "Debian's chromium is not installed (.ci/run installs it)"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _open(browser, url: str, size=(900, 600)):
    context = browser.new_context(viewport={"width": size[0], "height": size[1]})
    page = context.new_page()
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    return context, page, errors


def _pixels(png: bytes) -> np.ndarray:
    return mpimg.imread(io.BytesIO(png), format="png")[..., :3]


def _robot_pixels(img: np.ndarray) -> int:
    count = 0
    for rgb in ROBOT_COLOURS.values():
        count += int(np.sum(np.all(np.abs(img - np.array(rgb)) < COLOUR_TOL, axis=-1)))
    return count


def _two_shots(browser, page_file: Path, gap_ms: int) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Screenshots of an animation page 0.4 s after its canvas appears and ``gap_ms`` later, with console errors."""
    context, page, errors = _open(browser, page_file.as_uri())
    try:
        page.wait_for_selector("canvas", timeout=30_000)
        page.wait_for_timeout(400)
        early = _pixels(page.screenshot())
        page.wait_for_timeout(gap_ms)
        late = _pixels(page.screenshot())
    finally:
        context.close()
    return early, late, errors


def test_animation_draws_the_robot_and_moves(browser, paper_dir):
    early, late, errors = _two_shots(browser, paper_dir / "animation.html", 2000)
    assert not errors, errors
    for shot in (early, late):
        assert shot.std() > 0.02, "blank canvas"
        assert _robot_pixels(shot) > MIN_ROBOT_PIXELS, "the robot's colours are not on the canvas"
    changed = np.mean(np.any(np.abs(early - late) > 0.05, axis=-1))
    assert changed > MIN_FRAME_DIFFERENCE, f"the two animation times look the same ({changed:.4f} changed)"


def test_index_page_shows_table_figures_and_animation(browser, paper_dir):
    context, page, errors = _open(browser, (paper_dir / "index.html").as_uri(), size=(1200, 900))
    try:
        page.wait_for_load_state("load")
        images = page.eval_on_selector_all("img", "imgs => imgs.map(i => [i.getAttribute('src'), i.naturalWidth])")
        rows = page.eval_on_selector_all("table tr", "rows => rows.length")
        frame = page.frame_locator("iframe")
        frame.locator("canvas").wait_for(timeout=30_000)
        page.locator("iframe").scroll_into_view_if_needed()
        page.wait_for_timeout(800)
        shot = _pixels(page.locator("iframe").screenshot())
    finally:
        context.close()
    assert not errors, errors
    assert len(images) == 8 and all(width > 100 for _, width in images), images
    assert rows >= 9 + 3
    assert _robot_pixels(shot) > MIN_ROBOT_PIXELS


def test_tiago_animation_draws_its_meshes_and_moves(browser, tmp_path_factory):
    out = tmp_path_factory.mktemp("tiago")
    examples = Path(__file__).resolve().parent.parent / "examples"
    assert main(["torques", str(examples / "tiago_arc.toml"), "--out", str(out)]) == 0
    early, late, errors = _two_shots(browser, out / "animation.html", 2500)
    assert not errors, errors
    # TIAGo is drawn in white and grey over the blue sky: count near-white pixels.
    for shot in (early, late):
        assert np.sum(np.all(shot > 0.85, axis=-1)) > 2000
    assert np.mean(np.any(np.abs(early - late) > 0.05, axis=-1)) > MIN_FRAME_DIFFERENCE
