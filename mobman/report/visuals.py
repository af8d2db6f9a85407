"""The URDF the viewer draws: every visual drawable, nothing aborted for a missing file.

- A visual mesh whose file is not found is drawn as its link's first
  collision shape that can be drawn (a primitive, or a mesh that is there),
  else as a box of :data:`PLACEHOLDER_SIZE`; a warning names the file and
  the link.
- A material with a texture and no colour (three.js would draw it black:
  Pinocchio reads no colour as black) gets the texture's mean colour, or
  :data:`NEUTRAL_GREY` when the image cannot be read (a warning says so).
- Meshes that are found get their resolved path, so Pinocchio reads the same
  file mobman measured.

The links, joints and inertias are untouched: the model built from the
original URDF fits the visuals built from this one.
"""

from __future__ import annotations

import copy
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from mobman.errors import MobmanWarning, RobotError
from mobman.robot.wheels import resolve_mesh

PLACEHOLDER_SIZE = 0.05
"""[m] edge of the box drawn for a visual whose mesh is missing and whose link has no drawable collision shape."""
NEUTRAL_GREY = (0.6, 0.6, 0.6, 1.0)
"""RGBA of a texture-only material whose image cannot be read."""


def _found(mesh: ET.Element, package_dirs: tuple[str, ...], base: Path | None) -> Path | None:
    try:
        return resolve_mesh(mesh.get("filename", ""), package_dirs, base)
    except RobotError:
        return None


def _mean_colour(path: Path) -> tuple[float, float, float, float] | None:
    """The mean RGBA of an image [0, 1], or None when it cannot be read."""
    try:
        from PIL import Image

        with Image.open(path) as image:
            pixels = np.asarray(image.convert("RGBA"), dtype=float) / 255.0
    except Exception:  # Pillow raises many types for unreadable images
        return None
    mean = pixels.reshape(-1, 4).mean(axis=0)
    return float(mean[0]), float(mean[1]), float(mean[2]), float(mean[3])


def _colour_textures(root: ET.Element, package_dirs: tuple[str, ...], base: Path | None) -> None:
    materials = [*root.findall("material"), *root.findall("link/visual/material")]
    for material in materials:
        texture = material.find("texture")
        if texture is None or material.find("color") is not None:
            continue
        name = texture.get("filename", "")
        path = _found(texture, package_dirs, base) if name else None
        rgba = None if path is None else _mean_colour(path)
        if rgba is None:
            rgba = NEUTRAL_GREY
            warnings.warn(
                f"material {material.get('name')!r}: its texture {name!r} cannot be read; drawn in a neutral grey",
                MobmanWarning,
                stacklevel=3,
            )
        ET.SubElement(material, "color", rgba=" ".join(f"{c:.4g}" for c in rgba))


def _substitute(link: ET.Element, visual: ET.Element, package_dirs: tuple[str, ...], base: Path | None) -> str:
    """Replace ``visual``'s geometry (and origin) with the link's first drawable collision shape, else a box."""
    for collision in link.findall("collision"):
        geometry = collision.find("geometry")
        if geometry is None:
            continue
        shape = next(iter(geometry), None)
        if shape is None or (shape.tag == "mesh" and _found(shape, package_dirs, base) is None):
            continue
        if shape.tag not in ("box", "cylinder", "sphere", "mesh"):
            continue
        for tag in ("geometry", "origin"):
            old = visual.find(tag)
            if old is not None:
                visual.remove(old)
        origin = collision.find("origin")
        if origin is not None:
            visual.insert(0, copy.deepcopy(origin))
        drawn = copy.deepcopy(geometry)
        if shape.tag == "mesh":
            drawn[0].set("filename", str(_found(shape, package_dirs, base)))
        visual.append(drawn)
        return f"its collision {shape.tag}"
    geometry = visual.find("geometry")
    if geometry is None:  # only visuals with a mesh come here
        geometry = ET.SubElement(visual, "geometry")
    for child in list(geometry):
        geometry.remove(child)
    ET.SubElement(geometry, "box", size=" ".join([f"{PLACEHOLDER_SIZE:g}"] * 3))
    return f"a {PLACEHOLDER_SIZE * 100:g} cm box (the link has no collision shape to draw)"


def drawable_urdf(text: str, package_dirs: tuple[str, ...], base: Path | None) -> str:
    """The URDF ``text`` with missing visual meshes replaced and texture-only materials coloured (see the module)."""
    root = ET.fromstring(text)
    _colour_textures(root, package_dirs, base)
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            path = _found(mesh, package_dirs, base)
            if path is not None:
                mesh.set("filename", str(path))
                continue
            name = mesh.get("filename")
            drawn = _substitute(link, visual, package_dirs, base)
            warnings.warn(
                f"link {link.get('name')!r}: visual mesh {name!r} is not found; drawn as {drawn}",
                MobmanWarning,
                stacklevel=2,
            )
    return ET.tostring(root, encoding="unicode")
