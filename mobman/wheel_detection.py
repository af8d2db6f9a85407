"""Find a differential drive in a URDF: two driven wheels, their radius, track and sides.

Driven wheels are the ``continuous`` joints whose child link carries a
cylinder (collision geometry first, then visual); the cylinder's radius is
the wheel's. Names given by the user override the search. Other continuous
joints (caster swivels and caster wheels) are passive: they are locked, so
casters are ignored as in the paper. Sides and track are read from the
Pinocchio model at its neutral configuration: the left wheel has the larger
y in the root frame, and each wheel's axis must be horizontal and lateral.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import yourdfpy

from mobman.errors import RobotError

AXIS_TOL = 1e-6  # |axis . y| must be within this of 1
CENTRE_TOL = 1e-6  # [m] the axle's midpoint must lie on the root frame's x axis


@dataclass(frozen=True)
class DriveGeometry:
    """left, right: joint names; radius [m]; track [m]; axle_x: the axle midpoint's x in the root frame [m]."""

    left: str
    right: str
    radius: float
    track: float
    axle_x: float
    passive: tuple[str, ...]


def parse_urdf(text: str, source: str) -> yourdfpy.URDF:
    """The URDF parsed by yourdfpy (which then retries with a lenient parser: its chatter is silenced)."""
    sink = io.StringIO()
    try:
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            return yourdfpy.URDF.load(io.BytesIO(text.encode("utf-8")), load_meshes=False, build_scene_graph=False,
                                      build_collision_scene_graph=False)  # fmt: skip
    except Exception as exc:  # yourdfpy raises lxml, KeyError, ValueError... for bad files
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if isinstance(exc, KeyError):
            first = f"an element lacks its {first} attribute"
        raise RobotError(f"{source} does not parse as URDF: {first}") from exc


def _cylinder_radius(link: yourdfpy.Link) -> float | None:
    for geom in [*link.collisions, *link.visuals]:
        if geom.geometry is not None and geom.geometry.cylinder is not None:
            return float(geom.geometry.cylinder.radius)
    return None


def find_drive(urdf: yourdfpy.URDF, model: pin.Model, source: str, wheels: Sequence[str] | None) -> DriveGeometry:
    joints = {j.name: j for j in urdf.robot.joints}
    links = {link.name: link for link in urdf.robot.links}
    continuous = [j.name for j in urdf.robot.joints if j.type == "continuous"]
    if wheels is not None:
        names = list(wheels)
        if len(names) != 2:
            raise RobotError(f"name exactly two driven wheels (left, right), got {names}")
        for name in names:
            if name not in joints:
                raise RobotError(f"{source} has no joint named {name!r} (continuous joints: {continuous})")
            if joints[name].type != "continuous":
                raise RobotError(f"wheel joint {name!r} is {joints[name].type}, not continuous")
    else:
        names = [n for n in continuous if _cylinder_radius(links[joints[n].child]) is not None]
        if len(names) != 2:
            raise RobotError(
                f"{source} has {len(names)} driven wheels (continuous joints whose link is a cylinder: {names}); "
                "a differential drive needs two: name them with wheels=(left, right)"
            )
    radii = []
    for name in names:
        radius = _cylinder_radius(links[joints[name].child])
        if radius is None or not radius > 0:
            raise RobotError(f"wheel {name!r}: its link {joints[name].child!r} has no cylinder to give a radius")
        radii.append(radius)
    if abs(radii[0] - radii[1]) > 1e-9:
        raise RobotError(f"wheels of different radii ({radii[0]} m and {radii[1]} m) are not supported")
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    centres, axes = [], []
    for name in names:
        placement = data.oMi[model.getJointId(name)]
        centres.append(placement.translation.copy())
        axis = placement.rotation @ np.asarray(joints[name].axis, dtype=float)
        if abs(abs(axis[1]) - 1.0) > AXIS_TOL:
            raise RobotError(f"wheel {name!r} turns about {axis.round(6).tolist()} in the root frame, not sideways")
        if axis[1] < 0:
            raise RobotError(f"wheel {name!r} has its axis along -y: a positive rate would roll backwards")
        axes.append(axis)
    left, right = (0, 1) if centres[0][1] > centres[1][1] else (1, 0)
    mid = (centres[0] + centres[1]) / 2
    if abs(mid[1]) > CENTRE_TOL:
        raise RobotError(f"the wheel axle's midpoint is at y={mid[1]:.6g} m: the root frame must be on the centre line")
    passive = tuple(n for n in continuous if n not in names)
    return DriveGeometry(names[left], names[right], radii[0], float(abs(centres[0][1] - centres[1][1])),
                         float(mid[0]), passive)  # fmt: skip
