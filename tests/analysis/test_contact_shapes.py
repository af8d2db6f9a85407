"""Ground contacts as the collision geometry has them: casters a few mm above or into the ground, boxes, meshes,
declared contacts; and the tip-over margin they give (closed form: distance from a centred ZMP to the hull)."""

from __future__ import annotations

import numpy as np
import pytest

from mobman import load_robot
from mobman.analysis.contact import ContactError, contact_geometry
from mobman.analysis.contact.geometry import CONTACT_TOL, DeclaredContactError
from tests.support.urdfs import joint, link, prism_stl, robot_text, wheel, write

POINT_TOL = 1e-12  # [m] contact points against their closed form
CASTER_X = -0.3  # [m] the casters' x (behind the axle)
BALL = 0.03  # [m] a ball caster's radius


def _ball(name: str, y: float, height: float) -> str:
    """A ball caster fixed to the base whose lowest point lies ``height`` above the ground (z = 0)."""
    geometry = f'<geometry><sphere radius="{BALL}"/></geometry>'
    return link(name, geometry) + joint(f"{name}_joint", "base_link", name, f"{CASTER_X} {y} {BALL + height}",
                                        kind="fixed")  # fmt: skip


def _robot(tmp_path, *casters: str):
    return load_robot(write(tmp_path, robot_text(wheel("left"), wheel("right"), *casters)))


@pytest.mark.parametrize("height", [0.002, -0.002, 0.0049])
def test_casters_a_few_mm_above_or_into_the_ground_are_contacts(tmp_path, height):
    robot = _robot(tmp_path, _ball("ball_left", 0.1, height), _ball("ball_right", -0.1, height))
    geom = contact_geometry(robot)
    assert geom.names == ("wheel_left_joint", "wheel_right_joint", "ball_left", "ball_right")
    np.testing.assert_allclose(geom.points[2:], [[CASTER_X, 0.1, 0.0], [CASTER_X, -0.1, 0.0]], atol=POINT_TOL)
    np.testing.assert_allclose(geom.heights[2:], [height, height], atol=POINT_TOL)
    # the support polygon: the axle ends (0, +-0.25) and the casters (-0.3, +-0.1); a ZMP at p = (-0.2, 0) lies
    # 0.2 m from the axle edge, 0.1 m from the casters' edge and |d x (p - a)| / |d| from each side edge
    from mobman.analysis.contact import signed_distance

    p, a, d = np.array([-0.2, 0.0]), np.array([0.0, 0.25]), np.array([CASTER_X, 0.1 - 0.25])
    side = abs(d[0] * (p - a)[1] - d[1] * (p - a)[0]) / np.linalg.norm(d)
    margin = signed_distance(p[None], geom.polygon)[0]
    assert margin == pytest.approx(min(0.2, p[0] - CASTER_X, side), abs=POINT_TOL)


def test_a_caster_beyond_the_tolerance_is_not_a_contact(tmp_path):
    robot = _robot(tmp_path, _ball("ball_left", 0.1, CONTACT_TOL + 1e-3), _ball("ball_right", -0.1, -0.002))
    assert contact_geometry(robot).names[2:] == ("ball_right",)


def test_box_casters_touch_at_their_bottom_face_centre(tmp_path):
    """A 3 x 2 x 2 cm box turned 90 deg about x (TurtleBot3's casters): its 2 cm edge is vertical, centre 1 cm up."""

    def box(name: str, y: float) -> str:
        geometry = '<origin xyz="0 0.001 0"/><geometry><box size="0.03 0.02 0.02"/></geometry>'
        return link(name, geometry) + joint(f"{name}_joint", "base_link", name, f"{CASTER_X} {y} 0.0115",
                                            kind="fixed", rpy="-1.5707963267948966 0 0")  # fmt: skip

    geom = contact_geometry(_robot(tmp_path, box("box_left", 0.1), box("box_right", -0.1)))
    assert geom.names[2:] == ("box_left", "box_right")
    np.testing.assert_allclose(geom.points[2:, :2], [[CASTER_X, 0.1], [CASTER_X, -0.1]], atol=1e-9)
    np.testing.assert_allclose(geom.heights[2:], [0.0005, 0.0005], atol=1e-9)  # 11.5 - 1 (origin) - 10 mm
    assert geom.sources[2:] == ("collision box", "collision box")


def test_a_mesh_touches_at_each_group_of_its_lowest_vertices(tmp_path):
    """Two 8-gon feet of one mesh, 0.4 m apart: two contacts, each at its foot's bottom centre."""
    prism_stl(tmp_path / "foot.stl", 0.02, 8, 0.01, np.pi / 8)  # an 8-gon about y with a flat bottom face
    feet = "".join(f'<collision><origin xyz="{CASTER_X} {y} 0.0185"/><geometry><mesh filename="foot.stl"/>'
                   f"</geometry></collision>" for y in (0.2, -0.2))  # fmt: skip
    text = robot_text(wheel("left"), wheel("right")).replace("</robot>", "")
    text = text.replace('<link name="base_link">', f'<link name="base_link">{feet}', 1) + "</robot>\n"
    geom = contact_geometry(load_robot(write(tmp_path, text)))
    bottom = 0.02 * np.cos(np.pi / 8)  # the flat face's depth below the prism's axis
    assert geom.names[2:] == ("base_link[1]", "base_link[2]")
    np.testing.assert_allclose(geom.points[2:, :2], [[CASTER_X, 0.2], [CASTER_X, -0.2]], atol=1e-9)
    np.testing.assert_allclose(geom.heights[2:], [0.0185 - bottom] * 2, atol=1e-9)


def test_declared_contacts_replace_the_found_ones(tmp_path):
    path = write(tmp_path, robot_text(wheel("left"), wheel("right"), _ball("ball", 0.0, 0.02)))
    with pytest.raises(ContactError, match="2 collinear points"):  # 2 cm up: not a contact, no support polygon
        contact_geometry(load_robot(path))
    robot = load_robot(path, contacts=["ball", [0.3, 0.0]])
    geom = contact_geometry(robot)
    assert geom.names == ("wheel_left_joint", "wheel_right_joint", "ball", "point[2]")
    np.testing.assert_allclose(geom.points[2:], [[CASTER_X, 0.0, 0.0], [0.3, 0.0, 0.0]], atol=POINT_TOL)
    assert geom.heights[2] == pytest.approx(0.02, abs=POINT_TOL) and geom.sources[3] == "declared point"
    with pytest.raises(DeclaredContactError, match=r"\[ground\] contacts: 'nowhere' is not a link"):
        contact_geometry(load_robot(path, contacts=["nowhere"]))
    assert not issubclass(DeclaredContactError, ContactError)  # a user's typo is refused, not a skipped analysis


def test_info_lists_the_contacts_with_their_heights(tmp_path):
    from mobman.analysis.contact.geometry import contact_info

    lines = contact_info(_robot(tmp_path, _ball("ball_left", 0.1, 0.002), _ball("ball_right", -0.1, -0.002)))
    assert lines[0].startswith("ground contacts (collision shapes within 5 mm of the wheels' ground plane")
    assert "  ball_left: x -0.3000 m, y +0.1000 m, +2.0 mm above the ground (collision sphere)" in lines
    assert "  ball_right: x -0.3000 m, y -0.1000 m, -2.0 mm above the ground (collision sphere)" in lines
    bare = contact_info(_robot(tmp_path))
    assert len(bare) == 1 and "declare them ([ground] contacts = [" in bare[0]


@pytest.mark.parametrize("rpy", ["1.5707963267948966 0 0", "-1.5707963267948966 0 0", "1.5707963267948966 0 0.7"])
def test_a_level_cylinder_wheel_touches_at_the_middle_of_its_bottom_line(tmp_path, rpy):
    """A caster wheel as URDFs write one: a 4 cm wide cylinder turned level by rpy (pi/2 leaves 6e-17 in its
    axis' z): it touches below its centre, not at one end of its bottom line (2 cm sideways)."""
    radius = 0.04

    def roller(name: str, y: float) -> str:
        geometry = f'<origin rpy="{rpy}"/><geometry><cylinder radius="{radius}" length="0.04"/></geometry>'
        return link(name, geometry) + joint(f"{name}_joint", "base_link", name, f"{CASTER_X} {y} {radius}",
                                            kind="fixed")  # fmt: skip

    geom = contact_geometry(_robot(tmp_path, roller("roller_left", 0.1), roller("roller_right", -0.1)))
    assert geom.names[2:] == ("roller_left", "roller_right")
    np.testing.assert_allclose(geom.points[2:, :2], [[CASTER_X, 0.1], [CASTER_X, -0.1]], atol=POINT_TOL)
    np.testing.assert_allclose(geom.heights[2:], [0.0, 0.0], atol=POINT_TOL)


def _unread_mesh_link() -> str:
    """A platform link whose collision mesh is not there (a mesh package not installed: LoCoBot's Create 3
    without its meshes, HSR's base without hsrb_meshes)."""
    shape = '<geometry><mesh filename="package://missing_meshes/meshes/bump_caster.stl"/></geometry>'
    return link("bump_caster_link", shape) + joint("bump_caster_joint", "base_link", "bump_caster_link",
                                                   f"{CASTER_X} 0 0.01", kind="fixed")  # fmt: skip


def test_a_collision_mesh_that_cannot_be_read_is_said_with_the_contacts(tmp_path):
    robot = _robot(tmp_path, _ball("ball_left", 0.1, 0.0), _ball("ball_right", -0.1, 0.0), _unread_mesh_link())
    geom = contact_geometry(robot)
    assert geom.names[2:] == ("ball_left", "ball_right")
    assert len(geom.notes) == 1
    assert "'bump_caster_link' (bump_caster.stl: not found)" in geom.notes[0]
    assert "left out of the support polygon" in geom.notes[0]
    from mobman.analysis.contact.geometry import contact_info

    assert f"warning: {geom.notes[0]}" in contact_info(robot)


def test_no_support_polygon_says_which_collision_meshes_could_not_be_read(tmp_path):
    robot = _robot(tmp_path, _unread_mesh_link())
    with pytest.raises(ContactError, match=r"collinear points .*'bump_caster_link' \(bump_caster\.stl: not found\)"):
        contact_geometry(robot)
