"""URDFs written by the tests: a box-bodied base with wheels, casters and joints placed where a test needs them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

R, B = 0.1, 0.5  # [m] wheel radius and joint-origin track of the robots built here
INERTIA = '<inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
CYLINDER = f'<origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="{R}" length="0.04"/></geometry>'


def link(name: str, collision: str | None = None, visual: str | None = None) -> str:
    parts = [INERTIA]
    if collision is not None:
        parts.append(f"<collision>{collision}</collision>")
    if visual is not None:
        parts.append(f"<visual>{visual}</visual>")
    return f'<link name="{name}">{"".join(parts)}</link>'


def joint(name: str, parent: str, child: str, xyz: str, kind: str = "continuous", axis: str = "0 1 0",
          rpy: str = "0 0 0", extra: str = "") -> str:  # fmt: skip
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{extra}</joint>')  # fmt: skip


def wheel(side: str, collision: str | None = CYLINDER, y: float = B / 2, z: float = R, x: float = 0.0,
          visual: str | None = None) -> str:  # fmt: skip
    sign = 1 if side == "left" else -1
    return link(f"wheel_{side}_link", collision, visual) + joint(
        f"wheel_{side}_joint",
        "base_link",
        f"wheel_{side}_link",
        f"{x} {sign * y} {z}",
        extra='<limit effort="10" velocity="20"/>',
    )


def robot_text(*parts: str, name: str = "built") -> str:
    base = link("base_link", '<origin xyz="0 0 0.3"/><geometry><box size="0.6 0.4 0.2"/></geometry>')
    return f'<?xml version="1.0"?>\n<robot name="{name}">{base}{"".join(parts)}</robot>\n'


def write(tmp_path: Path, text: str, name: str = "robot.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def prism_stl(path: Path, circumradius: float, n: int, width: float, phase: float) -> None:
    """An n-gon prism about the y axis (vertex k at angle phase + 2 pi k / n in the x-z plane), ASCII STL."""
    angles = phase + 2 * np.pi * np.arange(n) / n
    ring = [(circumradius * math.cos(a), circumradius * math.sin(a)) for a in angles]
    facets = []
    for k in range(n):
        (x0, z0), (x1, z1) = ring[k], ring[(k + 1) % n]
        for y in (-width / 2, width / 2):
            facets.append(((0.0, y, 0.0), (x0, y, z0), (x1, y, z1)))  # the two faces
        facets.append(((x0, -width / 2, z0), (x1, -width / 2, z1), (x1, width / 2, z1)))  # the side
        facets.append(((x0, -width / 2, z0), (x1, width / 2, z1), (x0, width / 2, z0)))
    lines = ["solid prism"]
    for facet in facets:
        lines += ["facet normal 0 0 0", "outer loop", *(f"vertex {x!r} {y!r} {z!r}" for x, y, z in facet),
                  "endloop", "endfacet"]  # fmt: skip
    path.write_text("\n".join([*lines, "endsolid prism", ""]))


def mesh_geometry(filename: str) -> str:
    return f'<geometry><mesh filename="{filename}"/></geometry>'


def caster(name: str, x: float, y: float, wheel_radius: float = 0.05) -> str:
    """A swivel (continuous, vertical axis) carrying a caster wheel (continuous, lateral axis, a cylinder) whose
    lowest point is at z = 0, 2 cm behind the swivel."""
    tyre = (f'<origin rpy="1.5707963267948966 0 0"/>'
            f'<geometry><cylinder radius="{wheel_radius}" length="0.02"/></geometry>')  # fmt: skip
    swivel = joint(f"{name}_swivel_joint", "base_link", f"{name}_swivel_link", f"{x} {y} 0.1", axis="0 0 1")
    spin = joint(f"{name}_wheel_joint", f"{name}_swivel_link", f"{name}_wheel_link", f"-0.02 0 {wheel_radius - 0.1}")
    return link(f"{name}_swivel_link") + swivel + link(f"{name}_wheel_link", tyre) + spin
