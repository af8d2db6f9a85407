"""STL visuals read without Pinocchio: the same page as when assimp reads them, and Pinocchio never given one."""

from __future__ import annotations

import struct

import numpy as np
import pinocchio as pin
import pytest

import mobman.report.animation as animation
from mobman.errors import ViewerError
from mobman.report.animation import animation_html
from mobman.report.stl_meshes import stl_vertices
from tests.support.viewer_robots import CUBE, CUBE_FACES, robot_with_platform_mesh, straight_motion

# An off-centre, uneven box (the camera frames its bounding box), values exact in float32 and in text.
BOX = CUBE * np.array([1.0, 0.5, 0.25]) + np.array([0.25, -0.125, 0.5])


def binary_stl(vertices: np.ndarray) -> bytes:
    """Triangles of :data:`CUBE_FACES` over ``vertices`` as a binary STL (80-byte header, count, 50-byte records)."""
    out = b"solid looks like ascii but is binary".ljust(80, b" ") + struct.pack("<I", len(CUBE_FACES))
    for face in CUBE_FACES:
        out += struct.pack("<12fH", 0.0, 0.0, 0.0, *vertices[list(face)].ravel(), 0)
    return out


def ascii_stl(vertices: np.ndarray) -> str:
    facets = ""
    for face in CUBE_FACES:
        corners = "".join(f"  vertex {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in vertices[list(face)])
        facets += f"facet normal 0 0 0\n outer loop\n{corners} endloop\nendfacet\n"
    return f"solid box\n{facets}endsolid box\n"


def _page(robot) -> str:
    t, q = straight_motion(robot, n=5, length=0.3)
    return animation_html(robot, t, q)


@pytest.mark.parametrize("kind", ["binary", "ascii"])
def test_stl_files_read_here_give_the_page_assimp_gives(tmp_path, monkeypatch, kind):
    path = tmp_path / "box.stl"
    if kind == "binary":
        path.write_bytes(binary_stl(BOX))
    else:
        path.write_text(ascii_stl(BOX))
    np.testing.assert_array_equal(stl_vertices(path), BOX[np.ravel(CUBE_FACES)])
    robot = robot_with_platform_mesh(tmp_path, "box.stl")  # scaled 1 x 0.52 x 0.25 in the URDF
    given: list[str] = []
    build = pin.buildGeomFromUrdfString

    def recording(model, urdf, *args, **kwargs):  # type: ignore[no-untyped-def]
        given.append(urdf)
        return build(model, urdf, *args, **kwargs)

    monkeypatch.setattr(pin, "buildGeomFromUrdfString", recording)
    page = _page(robot)
    assert given and not any(".stl" in urdf for urdf in given)  # Pinocchio read no STL file
    monkeypatch.setattr(animation, "without_stl_meshes", lambda urdf: (urdf, {}))  # assimp reads it, as before
    assert page == _page(robot)


def test_a_file_that_is_not_stl_is_left_to_pinocchio_which_refuses_it(tmp_path):
    (tmp_path / "box.stl").write_bytes(b"not a mesh at all")
    assert stl_vertices(tmp_path / "box.stl") is None
    with pytest.raises(ViewerError, match="cannot build the robot's visuals"):
        _page(robot_with_platform_mesh(tmp_path, "box.stl"))
