"""STL meshes of a URDF's visuals, read without Pinocchio: what the animation needs of them, and no more.

Pinocchio's ``buildGeomFromUrdfString`` reads every mesh with assimp and builds its collision tree
(about 0.5 s for TIAGo's 24 STL files: benchmarks/end_to_end.py); the animation needs only each mesh's
file, scale and bounding box (to frame the camera), and meshcat reads the file itself. So
:func:`without_stl_meshes` gives the URDF with each STL visual's geometry replaced by a point-sized
sphere (same link, origin and material: Pinocchio still places it), and the meshes taken out, by the
name Pinocchio gives the visual (``{link}_{index}``). A file that does not read as STL stays in the URDF
for Pinocchio to read (and to refuse).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mobman.robot.stl import stl_vertices

__all__ = ["StlMesh", "stl_vertices", "without_stl_meshes"]


@dataclass(frozen=True)
class StlMesh:
    """An STL visual taken out of the URDF.

    Attributes:
        path: the file.
        scale: its URDF scale per axis [-].
        lo, hi: corners of its bounding box in the visual's frame, scaled [m].
    """

    path: Path
    scale: tuple[float, float, float]
    lo: NDArray[np.float64]
    hi: NDArray[np.float64]



def _scale(mesh: ET.Element) -> tuple[float, float, float] | None:
    try:
        values = [float(v) for v in mesh.get("scale", "1 1 1").split()]
    except ValueError:
        return None
    return (values[0], values[1], values[2]) if len(values) == 3 else None


def without_stl_meshes(urdf: str) -> tuple[str, dict[str, StlMesh]]:
    """The URDF (meshes already resolved to files: :func:`mobman.report.visuals.drawable_urdf`) with every
    readable STL visual replaced by a point-sized sphere, and those meshes by Pinocchio's visual name."""
    root = ET.fromstring(urdf)
    taken: dict[str, StlMesh] = {}
    for link in root.findall("link"):
        for index, visual in enumerate(link.findall("visual")):
            geometry = visual.find("geometry")
            mesh = None if geometry is None else geometry.find("mesh")
            if geometry is None or mesh is None or not mesh.get("filename", "").lower().endswith(".stl"):
                continue
            path, scale = Path(mesh.get("filename", "")), _scale(mesh)
            vertices = stl_vertices(path) if scale is not None else None
            if vertices is None or scale is None:
                continue
            scaled = vertices * np.asarray(scale)
            taken[f"{link.get('name')}_{index}"] = StlMesh(path, scale, scaled.min(axis=0), scaled.max(axis=0))
            geometry.remove(mesh)
            ET.SubElement(geometry, "sphere", radius="1e-6")
    return ET.tostring(root, encoding="unicode"), taken
