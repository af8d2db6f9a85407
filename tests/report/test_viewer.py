"""The recorded animation page without a browser: no server, the scene commands, the camera, colours, overlays.

The page's commands are decoded from the page itself (base64 msgpack, as
the viewer reads them). The Chromium side is in test_browser.py.
"""

from __future__ import annotations

import base64
import json
import multiprocessing
import os
import re
import socket
import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import psutil
import pytest
import umsgpack
import zmq

import mobman
from mobman.errors import MobmanError
from mobman.files.results import ResultFile, layout
from mobman.report.animation import CAMERA_FOV, FRAME_RATE, Overlay, animation_html
from mobman.report.scene import Recorder
from mobman.report.view import view_result
from tests.support.viewer_robots import (
    CUBE,
    CUBE_FACES,
    cube_dae,
    robot_with_platform_mesh,
    straight_motion,
)

POSITION_TOL = 1e-9  # [m] packed values are float64
NDC_LIMIT = 1.0  # a point is in view when its normalised device coordinates lie within +-1


def cube_obj(mtl: str | None) -> str:
    head = f"mtllib {mtl}\nusemtl paint\n" if mtl else ""
    vertices = "".join(f"v {x:g} {y:g} {z:g}\n" for x, y, z in CUBE)
    return head + vertices + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in CUBE_FACES)


def page_commands(page: str) -> list[dict]:
    """The scene commands a page replays, decoded from it."""
    packed = json.loads(re.search(r"for \(const packed of (\[.*?\])\)", page, re.S).group(1))
    return [umsgpack.unpackb(base64.b64decode(c)) for c in packed]


def objects(page: str) -> dict[str, dict]:
    return {c["path"]: c["object"] for c in page_commands(page) if c["type"] == "set_object"}


def animation_tracks(page: str) -> dict[str, dict[str, np.ndarray]]:
    """{scene path: {track name: (frames, values) array}} of the page's animation."""
    (anim,) = [c for c in page_commands(page) if c["type"] == "set_animation"]
    out: dict[str, dict[str, np.ndarray]] = {}
    for a in anim["animations"]:
        out[a["path"]] = {tr["name"]: np.array([k["value"] for k in tr["keys"]]) for tr in a["clip"]["tracks"]}
    return out


def camera(page: str) -> tuple[np.ndarray, np.ndarray]:
    """The camera's position and target in the world (z up) [m]."""

    def world(v):  # meshcat's camera frame /Cameras/default/rotated has y up
        return np.array([v[0], -v[2], v[1]], dtype=float)

    (eye,) = [c["value"] for c in page_commands(page) if c["type"] == "set_property" and c["property"] == "position"]
    target = [float(v) for v in re.search(r"viewer\.controls\.target\.set\(([^)]*)\)", page).group(1).split(",")]
    return world(eye), world(target)


def ndc(points: np.ndarray, eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Normalised device coordinates (x, y) of world points seen by a pinhole camera looking from eye at target.

    Vertical field of view CAMERA_FOV; the horizontal one is taken as wide (a square page, the narrowest case).
    """
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = points - eye
    depth = d @ forward
    assert np.all(depth > 0), "a point is behind the camera"
    half = np.tan(np.radians(CAMERA_FOV) / 2)
    return np.stack([d @ right, d @ up], axis=-1) / (depth[:, None] * half)


def joint_origins(robot: mobman.Robot, q: np.ndarray) -> np.ndarray:
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    return np.array([f.translation for f in data.oMf])


# -- no server ----------------------------------------------------------------------------------------------


def _forbidden(*args, **kwargs):
    raise AssertionError("recording the animation started a process or opened a socket")


def test_recording_starts_no_process_and_opens_no_socket(monkeypatch, robot):
    me = psutil.Process()
    children = {p.pid for p in me.children(recursive=True)}
    listening = {c.laddr for c in me.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}
    for owner, name in [
        (socket.socket, "__init__"),
        (socket, "create_connection"),
        (subprocess.Popen, "__init__"),
        (os, "fork"),
        (os, "posix_spawn"),
        (os, "posix_spawnp"),
        (multiprocessing.Process, "start"),
        (zmq.Context, "socket"),
    ]:
        monkeypatch.setattr(owner, name, _forbidden)
    t, q = straight_motion(robot)
    page = animation_html(robot, t, q)
    wheels = np.zeros((len(t), 2))
    columns = {"t": t, "x_F": q[:, 0], "y_F": q[:, 1], "phi": q[:, 2], "theta_1": t, "theta_2": -t}
    columns.update({"theta_l": wheels[:, 0], "theta_r": wheels[:, 1]})
    page_of_result = view_result(ResultFile(Path("straight.csv"), robot, layout(robot), columns))
    monkeypatch.undo()
    assert {p.pid for p in me.children(recursive=True)} == children
    assert {c.laddr for c in me.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN} == listening
    for p in (page, page_of_result):
        assert "MeshCat.Viewer" in p and "<script src" not in p.replace(" ", "")
        assert "connect(" not in p.split("new MeshCat.Viewer", 1)[1]  # no websocket to a server


def test_the_page_needs_no_network_after_the_bundle(robot):
    page = animation_html(robot, *straight_motion(robot))
    ours = page.split("new MeshCat.Viewer", 1)[1]
    assert "http://" not in ours and "https://" not in ours and "fetch(" not in ours


# -- the recorder keeps what meshcat's server keeps ----------------------------------------------------------


def test_recorder_keeps_the_last_object_and_transform_per_path_and_drops_stale_properties():
    import meshcat.geometry as mg

    rec = Recorder()
    node = rec["a"]["b"]
    node.set_object(mg.Box([1.0, 1.0, 1.0]))
    node.set_property("visible", False)
    node.set_object(mg.Sphere(0.5))  # replaces the box and its properties
    node.set_property("opacity", 0.5)
    node.set_transform(np.diag([2.0, 2.0, 2.0, 1.0]))
    node.set_transform(np.eye(4))
    rec["/Cameras/default"].set_property("zoom", 2.0)
    commands = page_commands(rec.static_html())
    by_path = [(c["type"], c["path"]) for c in commands]
    assert by_path == [
        ("set_object", "/meshcat/a/b"),
        ("set_property", "/meshcat/a/b"),
        ("set_transform", "/meshcat/a/b"),
        ("set_property", "/Cameras/default"),
    ]
    assert commands[0]["object"]["geometries"][0]["type"] == "SphereGeometry"
    assert commands[1]["property"] == "opacity" and commands[2]["matrix"] == np.eye(4).flatten().tolist()


def test_the_page_title_is_escaped():
    page = Recorder().static_html(title="<b>robot</b>")
    assert "<title>&lt;b&gt;robot&lt;/b&gt;</title>" in page


# -- the camera frames the whole motion ----------------------------------------------------------------------


@pytest.mark.parametrize("length", [0.0, 1.0, 12.0])
def test_camera_keeps_the_robot_in_view_from_start_to_end(robot, length):
    t, q = straight_motion(robot, n=41, length=length, duration=4.0)
    q[:, 1] = 0.3 * length * np.sin(np.linspace(0.0, np.pi, len(t)))  # a bend, so both axes move
    eye, target = camera(animation_html(robot, t, q))
    for k in (0, len(t) // 2, len(t) - 1):
        xy = ndc(joint_origins(robot, q[k]), eye, target)
        assert np.all(np.abs(xy) <= NDC_LIMIT), (length, k, xy)


def test_camera_keeps_tiago_in_view_on_its_arc(tiago_arc):
    robot, t, q = tiago_arc
    eye, target = camera(animation_html(robot, t, q))
    for k in (0, len(t) - 1):
        assert np.all(np.abs(ndc(joint_origins(robot, q[k]), eye, target)) <= NDC_LIMIT)


@pytest.fixture(scope="module")
def tiago_arc():
    from mobman.dynamics.inverse import torques
    from mobman.files.scenario import load_scenario

    scenario = load_scenario(Path(__file__).resolve().parents[2] / "examples" / "tiago_arc.toml")
    result = torques(scenario.robot, scenario.motion())
    m = result.motion
    q, _, _ = scenario.robot.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
    return scenario.robot, m.t, q


# -- colours: the URDF's, else the mesh file's ----------------------------------------------------------------


def test_a_dae_without_urdf_colour_keeps_its_own_colours(tmp_path):
    (tmp_path / "cube.dae").write_text(cube_dae((0.1, 0.8, 0.2)))
    obj = objects(animation_html(*_still(robot_with_platform_mesh(tmp_path, "cube.dae"))))
    drawn = obj["/meshcat/robot/base_link_0/shape"]["object"]
    assert drawn["type"] == "_meshfile_object" and drawn["format"] == "dae"
    assert '<color sid="diffuse">0.1 0.8 0.2 1</color>' in drawn["data"]


def test_a_urdf_colour_wins_over_the_mesh_file(tmp_path):
    (tmp_path / "cube.dae").write_text(cube_dae((0.1, 0.8, 0.2)))
    obj = objects(animation_html(*_still(robot_with_platform_mesh(tmp_path, "cube.dae", urdf_colour=True))))
    drawn = obj["/meshcat/robot/base_link_0/shape"]
    assert drawn["object"]["type"] == "Mesh" and drawn["geometries"][0]["type"] == "_meshfile"
    grey = (round(0.55 * 255) << 16) + (round(0.6 * 255) << 8) + round(0.65 * 255)  # platform_grey
    assert drawn["materials"][0]["color"] == grey


@pytest.mark.parametrize(
    "files",
    [
        {"cube.dae": cube_dae(None)},  # no effect: nothing to keep
        {"cube.dae": cube_dae((0.1, 0.8, 0.2), image="missing.png")},  # a texture that is not there
        {"cube.obj": cube_obj(None)},  # no MTL library
        {"cube.obj": cube_obj("missing.mtl")},
    ],
)
def test_a_mesh_without_usable_colours_is_drawn_in_the_default_colour(tmp_path, files):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    obj = objects(animation_html(*_still(robot_with_platform_mesh(tmp_path, next(iter(files))))))
    drawn = obj["/meshcat/robot/base_link_0/shape"]
    assert drawn["object"]["type"] == "Mesh" and drawn["materials"][0]["type"] == "MeshPhongMaterial"


def test_an_obj_keeps_its_mtl_colours_and_a_dae_its_texture(tmp_path):
    (tmp_path / "cube.obj").write_text(cube_obj("paint.mtl"))
    (tmp_path / "paint.mtl").write_text("newmtl paint\nKd 0.8 0.1 0.8\nmap_Kd skin.png\n")
    (tmp_path / "skin.png").write_bytes(b"\x89PNG fake")
    obj = objects(animation_html(*_still(robot_with_platform_mesh(tmp_path, "cube.obj"))))
    drawn = obj["/meshcat/robot/base_link_0/shape"]["object"]
    assert drawn["type"] == "_meshfile_object" and drawn["format"] == "obj"
    assert "Kd 0.8 0.1 0.8" in drawn["mtl_library"]
    assert drawn["resources"] == {"skin.png": "data:image/png;base64," + base64.b64encode(b"\x89PNG fake").decode()}
    (tmp_path / "cube.dae").write_text(cube_dae((0.1, 0.8, 0.2), image="skin.png"))
    obj = objects(animation_html(*_still(robot_with_platform_mesh(tmp_path, "cube.dae"))))
    assert obj["/meshcat/robot/base_link_0/shape"]["object"]["resources"]["skin.png"].startswith("data:image/png")


def test_a_mesh_is_drawn_at_its_urdf_scale(tmp_path):
    (tmp_path / "cube.dae").write_text(cube_dae((0.1, 0.8, 0.2)))
    page = animation_html(*_still(robot_with_platform_mesh(tmp_path, "cube.dae")))
    (matrix,) = [
        c["matrix"]
        for c in page_commands(page)
        if c["type"] == "set_transform" and c["path"] == "/meshcat/robot/base_link_0/shape"
    ]
    np.testing.assert_allclose(np.reshape(matrix, (4, 4)), np.diag([1.0, 0.52, 0.25, 1.0]), atol=POSITION_TOL)


def _still(robot):
    t, q = straight_motion(robot, n=2, length=0.0)
    return robot, t, q


# -- overlays -----------------------------------------------------------------------------------------------


def test_overlays_follow_their_points_interpolated_on_the_frames(robot, rng):
    n = 7
    t = np.sort(rng.uniform(0.0, 2.0, n))
    t[0] = 0.0
    _, q = straight_motion(robot, n=n)
    zmp = rng.normal(size=(n, 1, 3))
    polygon = rng.normal(size=(n, 4, 3))
    page = animation_html(
        robot, t, q, overlays=[Overlay("zmp", (1.0, 0.0, 1.0), zmp), Overlay("support", (0.0, 0.5, 1.0), polygon)]
    )
    tracks = animation_tracks(page)
    frames = np.arange(0.0, t[-1] + 1e-12, 1.0 / FRAME_RATE)

    def at_frames(x):  # linear interpolation of (n, 3) samples at the frame times, by coordinate
        return np.stack([np.interp(frames, t, x[:, c]) for c in range(3)], axis=-1)

    np.testing.assert_allclose(tracks["/meshcat/overlays/zmp"][".position"], at_frames(zmp[:, 0]), atol=POSITION_TOL)
    corners = [at_frames(polygon[:, j]) for j in range(4)]
    for j in range(4):  # a closed polyline: tube j joins corner j to corner j + 1 (mod 4)
        a, b = corners[j], corners[(j + 1) % 4]
        track = tracks[f"/meshcat/overlays/support/{j}"]
        np.testing.assert_allclose(track[".position"], 0.5 * (a + b), atol=POSITION_TOL)
        np.testing.assert_allclose(track[".scale"][:, 1], np.linalg.norm(b - a, axis=1), atol=POSITION_TOL)
        quat = track[".quaternion"]  # three.js order x, y, z, w; the tube's axis is its y axis
        axis = [pin.Quaternion(w, x, y, z).matrix()[:, 1] for x, y, z, w in quat]
        np.testing.assert_allclose(axis, (b - a) / np.linalg.norm(b - a, axis=1)[:, None], atol=1e-9)
    drawn = objects(page)
    assert drawn["/meshcat/overlays/zmp"]["materials"][0]["color"] == 0xFF00FF
    assert drawn["/meshcat/overlays/support/0"]["geometries"][0]["type"] == "CylinderGeometry"


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: Overlay("", (1, 0, 0), np.zeros((2, 1, 3))), "non-empty string"),
        (lambda: Overlay("a/b", (1, 0, 0), np.zeros((2, 1, 3))), "without '/'"),
        (lambda: Overlay("zmp", (1, 0), np.zeros((2, 1, 3))), "3 values in [0, 1]"),
        (lambda: Overlay("zmp", (1, 0, 2), np.zeros((2, 1, 3))), "got (1, 0, 2)"),
        (lambda: Overlay("zmp", ("red", 0, 0), np.zeros((2, 1, 3))), "must be numbers"),
        (lambda: Overlay("zmp", (1, 0, 0), np.zeros((2, 3))), "got (2, 3)"),
        (lambda: Overlay("zmp", (1, 0, 0), np.zeros((2, 0, 3))), "k >= 1"),
        (lambda: Overlay("zmp", (1, 0, 0), np.full((2, 1, 3), np.nan)), "not finite at sample 0"),
    ],
)
def test_bad_overlays_are_refused(make, message):
    with pytest.raises(MobmanError, match=re.escape(message)):
        make()


def test_overlays_must_match_the_motion(robot):
    t, q = straight_motion(robot, n=5)
    with pytest.raises(MobmanError, match="overlay 'zmp' has 4 samples, the motion 5"):
        animation_html(robot, t, q, overlays=[Overlay("zmp", (1, 0, 0), np.zeros((4, 1, 3)))])
    twice = [Overlay("zmp", (1, 0, 0), np.zeros((5, 1, 3)))] * 2
    with pytest.raises(MobmanError, match="two overlays are named 'zmp'"):
        animation_html(robot, t, q, overlays=twice)


def test_bad_configurations_are_refused(robot):
    t, q = straight_motion(robot, n=5)
    with pytest.raises(MobmanError, match=r"configurations must be \(5, 9\)"):
        animation_html(robot, t, q[:, :4])
    with pytest.raises(MobmanError, match="at least 2 samples"):
        animation_html(robot, t[:1], q[:1])
