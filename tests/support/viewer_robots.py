"""Robots and motions made for the viewer and browser tests: the paper's robot with a mesh platform, a cube."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

import mobman
from mobman.robot.paper_description import paper_urdf

PLATFORM_BOX = '<geometry><box size="1 0.52 0.25"/></geometry>\n      <material name="platform_grey"/>'


CUBE = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])


CUBE_FACES = [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4)]


CUBE_FACES += [(2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)]


def cube_dae(rgb: tuple[float, float, float] | None, image: str | None = None) -> str:
    """A unit cube in COLLADA, with a diffuse colour (an effect) or none, optionally naming a texture image."""
    effect = material = bind = images = ""
    if rgb is not None:
        r, g, b = rgb
        effect = (
            '<library_effects><effect id="fx"><profile_COMMON><technique sid="common"><phong>'
            f'<diffuse><color sid="diffuse">{r} {g} {b} 1</color></diffuse>'
            "</phong></technique></profile_COMMON></effect></library_effects>"
            '<library_materials><material id="mat"><instance_effect url="#fx"/></material></library_materials>'
        )
        material = ' material="mat"'
        bind = (
            '<bind_material><technique_common><instance_material symbol="mat" target="#mat"/>'
            "</technique_common></bind_material>"
        )
    if image is not None:
        images = f'<library_images><image id="img"><init_from>{image}</init_from></image></library_images>'
    xyz = " ".join(f"{v:g}" for v in CUBE.ravel())
    tri = " ".join(str(i) for face in CUBE_FACES for i in face)
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
{images}{effect}
<library_geometries><geometry id="box"><mesh>
<source id="pos"><float_array id="pos-a" count="24">{xyz}</float_array><technique_common>
<accessor source="#pos-a" count="8" stride="3"><param name="X" type="float"/><param name="Y" type="float"/>
<param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="vtx"><input semantic="POSITION" source="#pos"/></vertices>
<triangles count="12"{material}><input semantic="VERTEX" source="#vtx" offset="0"/><p>{tri}</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="scene"><node id="n"><instance_geometry url="#box">{bind}
</instance_geometry></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"""


def robot_with_platform_mesh(folder: Path, mesh: str, urdf_colour: bool = False) -> mobman.Robot:
    """The paper's robot with its platform box drawn by a mesh file (scaled to the box), with or without URDF colour."""
    material = '\n      <material name="platform_grey"/>' if urdf_colour else ""
    visual = f'<geometry><mesh filename="{folder / mesh}" scale="1 0.52 0.25"/></geometry>{material}'
    text = paper_urdf()
    assert PLATFORM_BOX in text
    path = folder / "robot.urdf"
    path.write_text(text.replace(PLATFORM_BOX, visual, 1))
    return mobman.load_robot(path)


def straight_motion(robot: mobman.Robot, n: int = 11, length: float = 1.0, duration: float = 1.0):
    """Times [s] and configurations of the robot driving ``length`` [m] along x, arm at rest."""
    t = np.linspace(0.0, duration, n)
    q = np.tile(pin.neutral(robot.model), (n, 1))
    q[:, 0] = np.linspace(0.0, length, n)
    return t, q
