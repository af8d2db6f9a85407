"""What the viewer draws of a description as it comes: a missing mesh, a texture without a colour."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mobman.errors import MobmanWarning
from tests.support.cli_run import run
from tests.support.urdfs import joint, link, robot_text, wheel, write

COLOUR_TOL = 1e-3  # [-] a colour written with 4 significant digits


def _missing_mesh_robot(tmp_path):
    """The base's visual is a missing mesh (its collision is a box); the lidar has only a missing visual mesh."""
    text = robot_text(
        wheel("left"), wheel("right"),
        link("lidar_link", visual='<geometry><mesh filename="meshes/lidar.dae"/></geometry>'),
        joint("lidar_joint", "base_link", "lidar_link", "0.2 0 0.5", kind="fixed"),
        link("caster_link", '<geometry><sphere radius="0.05"/></geometry>'),
        joint("caster_joint", "base_link", "caster_link", "-0.3 0 0.05", kind="fixed"),
    )  # fmt: skip
    text = text.replace('<link name="base_link">', '<link name="base_link"><visual><geometry>'
                        '<mesh filename="package://nowhere/base.stl"/></geometry></visual>', 1)  # fmt: skip
    return write(tmp_path, text)


def test_missing_meshes_are_drawn_otherwise_with_a_warning(tmp_path):
    from mobman.report.visuals import PLACEHOLDER_SIZE, drawable_urdf

    text = _missing_mesh_robot(tmp_path).read_text()
    with pytest.warns(MobmanWarning) as caught:
        drawn = drawable_urdf(text, (), tmp_path)
    messages = [str(w.message) for w in caught]
    assert "link 'base_link': visual mesh 'package://nowhere/base.stl' is not found; drawn as its collision box" in (
        messages
    )
    assert any(m.startswith("link 'lidar_link': visual mesh 'meshes/lidar.dae' is not found; drawn as a 5 cm box")
               for m in messages)  # fmt: skip
    model = pin.buildModelFromXML(drawn)
    geom = pin.buildGeomFromUrdfString(model, drawn, pin.GeometryType.VISUAL)
    shapes = {g.name.rsplit("_", 1)[0]: g.geometry for g in geom.geometryObjects}
    np.testing.assert_allclose(2 * shapes["base_link"].halfSide, [0.6, 0.4, 0.2])  # its collision box
    np.testing.assert_allclose(2 * shapes["lidar_link"].halfSide, [PLACEHOLDER_SIZE] * 3)


def test_torques_with_a_missing_mesh_writes_everything_and_warns(tmp_path, capsys):
    robot = _missing_mesh_robot(tmp_path)
    scenario = tmp_path / "s.toml"
    scenario.write_text(f'robot = "{robot.name}"\nreference_offset = 0.2\n[time]\nduration = 0.4\ndt = 0.05\n'
                        '[platform]\ntype = "unicycle"\nspeed = [0.0, 0.2]\n')  # fmt: skip
    done = run(capsys, "torques", str(scenario), "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    assert "warning: link 'base_link': visual mesh 'package://nowhere/base.stl' is not found" in done.stderr
    assert (tmp_path / "out" / "animation.html").is_file()
    view = run(capsys, "view", str(tmp_path / "out" / "result.csv"), "--out", str(tmp_path / "v.html"))
    assert view.returncode == 0 and "lidar.dae' is not found" in view.stderr and (tmp_path / "v.html").is_file()


def test_texture_only_materials_get_the_texture_mean_colour(tmp_path):
    from PIL import Image

    from mobman.report.visuals import NEUTRAL_GREY, drawable_urdf

    Image.fromarray(np.array([[[255, 0, 0], [0, 0, 255]]], dtype=np.uint8)).save(tmp_path / "tex.png")
    material = '<material name="painted"><texture filename="tex.png"/></material>'
    broken = '<material name="lost"><texture filename="gone.png"/></material>'
    box = '<geometry><box size="0.1 0.1 0.1"/></geometry>'
    text = robot_text(wheel("left"), wheel("right"),
                      link("a_link", visual=box + '<material name="painted"/>'),
                      joint("a_joint", "base_link", "a_link", "0 0 0.5", kind="fixed"),
                      link("b_link", visual=box + broken),
                      joint("b_joint", "base_link", "b_link", "0 0 0.6", kind="fixed"))  # fmt: skip
    text = text.replace('<link name="base_link">', material + '<link name="base_link">', 1)
    with pytest.warns(MobmanWarning, match="material 'lost': its texture 'gone.png' cannot be read"):
        drawn = drawable_urdf(text, (), tmp_path)
    model = pin.buildModelFromXML(drawn)
    geom = pin.buildGeomFromUrdfString(model, drawn, pin.GeometryType.VISUAL)
    colours = {g.name.rsplit("_", 1)[0]: g.meshColor for g in geom.geometryObjects}
    np.testing.assert_allclose(colours["a_link"], [0.5, 0.0, 0.5, 1.0], atol=COLOUR_TOL)  # red and blue pixels
    np.testing.assert_allclose(colours["b_link"], NEUTRAL_GREY, atol=COLOUR_TOL)
