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
CONTROLS_BAR = 30  # rows at the top of the page where meshcat's black "Open Controls" bar sits
EDGE = 3  # [px] what is in view keeps this far from the page's edges
MIN_COLOUR_PIXELS = 150  # of a colour the sky and the grid never show
MIN_WHITE_PIXELS = 2000  # TIAGo is mostly white
MIN_OVERLAY_PIXELS = 40
MIN_OVERLAY_SHIFT = 20  # [px] between the start and the end of a 1.5 m drive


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


def _paused_shots(browser, page_file: Path, times: tuple[float, ...]) -> tuple[list[np.ndarray], list[str]]:
    """Screenshots of an animation page paused at each of ``times`` [s] (clamped to its span), with console errors."""
    context, page, errors = _open(browser, page_file.as_uri())
    try:
        page.wait_for_selector("canvas", timeout=30_000)
        page.wait_for_timeout(500)  # the page restarts its animation once its first frames are drawn
        shots = []
        for t in times:
            page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({t})")
            page.wait_for_timeout(300)
            shots.append(_pixels(page.screenshot()))
    finally:
        context.close()
    return shots, errors


def _orange(img: np.ndarray) -> np.ndarray:
    """TIAGo's orange base ring (URDF 1, 0.51, 0.05), lit: red-dominant, green about half of red, no blue."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 0.5) & (b < 0.25) & (g > 0.35 * r) & (g < 0.62 * r)


def _in_view(mask: np.ndarray) -> bool:
    rows, cols = np.nonzero(mask)
    h, w = mask.shape
    return rows.min() > CONTROLS_BAR + EDGE and rows.max() < h - EDGE and cols.min() > EDGE and cols.max() < w - EDGE


def test_tiago_page_is_coloured_and_keeps_the_robot_in_view(browser, tmp_path):
    """The page ``mobman view`` makes of TIAGo's result file (the robot loaded through its sidecar)."""
    from mobman.cli import main

    example = (Path(__file__).resolve().parents[2] / "examples" / "tiago_arc.toml").read_text()
    scenario = tmp_path / "tiago_arc.toml"
    scenario.write_text(example + "\n[outputs]\nfigures = false\nanimation = false\n")
    assert main(["torques", str(scenario), "--out", str(tmp_path / "arc")]) == 0
    page_file = tmp_path / "tiago.html"
    assert main(["view", str(tmp_path / "arc" / "result.csv"), "--out", str(page_file)]) == 0
    (start, end), errors = _paused_shots(browser, page_file, (0.0, 1e6))
    assert not errors, errors
    for shot in (start, end):
        shot[:CONTROLS_BAR] = 0.5  # neither robot nor background
        white = np.all(shot > 0.85, axis=-1)
        dark = np.all(shot < 0.2, axis=-1)
        assert np.sum(_orange(shot)) > MIN_COLOUR_PIXELS, "TIAGo's orange ring is not drawn"
        assert np.sum(white) > MIN_WHITE_PIXELS and np.sum(dark) > MIN_COLOUR_PIXELS
        assert _in_view(white | dark | _orange(shot)), "TIAGo leaves the view"
    assert np.mean(np.any(np.abs(start - end) > 0.05, axis=-1)) > MIN_FRAME_DIFFERENCE


def _overlay_pixels(page, name: str, shot: np.ndarray) -> np.ndarray:
    """The pixels an overlay covers in ``shot``: those that change when it is hidden."""
    node = f'viewer.scene_tree.find(["meshcat", "overlays", "{name}"]).object'
    page.evaluate(f"{node}.visible = false; viewer.set_dirty()")
    page.wait_for_timeout(300)
    hidden = _pixels(page.screenshot())
    page.evaluate(f"{node}.visible = true; viewer.set_dirty()")
    page.wait_for_timeout(300)
    return np.any(np.abs(shot - hidden) > 0.1, axis=-1)


def test_mesh_file_colours_and_overlays_are_drawn(browser, tmp_path):
    from mobman.report.animation import Overlay, animation_html
    from tests.support.viewer_robots import cube_dae, robot_with_platform_mesh, straight_motion

    (tmp_path / "cube.dae").write_text(cube_dae((0.1, 0.8, 0.2)))  # the platform, green by its DAE effect
    robot = robot_with_platform_mesh(tmp_path, "cube.dae")
    t, q = straight_motion(robot, n=21, length=1.5, duration=2.0)
    ahead = np.c_[q[:, 0] + 0.6, np.zeros(len(t)), np.full(len(t), 0.6)][:, None, :]  # a point above the arm
    corners = np.array([[-1.1, -0.45, 0.02], [0.2, -0.45, 0.02], [0.2, 0.45, 0.02], [-1.1, 0.45, 0.02]])
    polygon = corners[None] + np.c_[q[:, 0], np.zeros((len(t), 2))][:, None, :]
    overlays = [Overlay("zmp", (1.0, 0.0, 1.0), ahead), Overlay("support", (1.0, 0.0, 1.0), polygon)]
    page_file = tmp_path / "cube.html"
    page_file.write_text(animation_html(robot, t, q, overlays=overlays))
    context, page, errors = _open(browser, page_file.as_uri())
    covered: dict[str, list[np.ndarray]] = {"zmp": [], "support": []}
    try:
        page.wait_for_selector("canvas", timeout=30_000)
        page.wait_for_timeout(500)
        for when in (0.0, 1e6):  # the start and the end
            page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({when})")
            page.wait_for_timeout(300)
            shot = _pixels(page.screenshot())
            r, g, b = shot[..., 0], shot[..., 1], shot[..., 2]
            assert np.sum((g > 0.5) & (r < 0.35) & (b < 0.4)) > 2000, "the DAE's green is not drawn"
            for name in covered:
                covered[name].append(_overlay_pixels(page, name, shot))
    finally:
        context.close()
    assert not errors, errors
    for name, (start, end) in covered.items():
        assert start.sum() > MIN_OVERLAY_PIXELS and end.sum() > MIN_OVERLAY_PIXELS, f"{name} is not drawn"
        moved = np.mean(np.nonzero(end), axis=1) - np.mean(np.nonzero(start), axis=1)
        assert np.linalg.norm(moved) > MIN_OVERLAY_SHIFT, f"{name} does not move with the motion"
