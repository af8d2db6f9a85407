"""Ground contacts of a robot from its URDF, the support polygon and signed distances to it.

Contacts are points on flat, rigid ground (world z up). The ground lies a
wheel radius below the drive wheels' centres (at the neutral
configuration). A drive wheel touches it straight below its centre. Every
other collision sphere or cylinder carried by the platform (a link rigidly
attached to the root link, or through a passive continuous joint such as a
caster swivel, which the robot locks) whose lowest point lies within
:data:`CONTACT_TOL` of the ground is a caster contact, at that lowest point.
Casters are taken at their neutral configuration and as frictionless (a
free swivel or a ball): they carry normal forces only.

Points are expressed in the root link's frame (x ahead, y left), whose
origin is F; the planar root joint keeps that frame's z axis vertical, so the
support polygon is fixed in it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.errors import MobmanError
from mobman.robot.robot import Robot
from mobman.robot.urdf_tree import parse_tree

CONTACT_TOL = 1e-3
"""[m] a collision shape whose lowest point is this close to the ground touches it."""
COLLINEAR_TOL = 1e-9
"""[m^2] twice the area below which three points count as collinear (hull construction)."""


class ContactError(MobmanError, ValueError):
    """Contact analysis cannot be done as asked (no support polygon, bad friction coefficient...)."""


@dataclass(frozen=True)
class ContactGeometry:
    """Where a robot touches the ground.

    Attributes:
        names: one per contact: the drive wheels' joint names, then each caster's link name.
        points: (K, 3) contact points in the root link's frame [m]; all at z = ``ground_z``.
        ground_z: height of the ground in the root link's frame [m] (world z of the ground too).
        drive: indices of the left and right drive wheels in ``names``.
        polygon: (P, 2) support polygon, the convex hull of the points' (x, y), counter-clockwise [m].
    """

    names: tuple[str, ...]
    points: NDArray[np.float64]
    ground_z: float
    drive: tuple[int, int]
    polygon: NDArray[np.float64]


def _lowest_point(kind: str, size: tuple[float, float], placement: pin.SE3) -> NDArray[np.float64]:
    """Lowest point of a sphere (radius) or cylinder (radius, length along its local z) placed in the root frame."""
    centre = placement.translation
    if kind == "sphere":
        return centre - np.array([0.0, 0.0, size[0]])
    radius, half = size[0], size[1] / 2.0
    axis = placement.rotation[:, 2]
    side = np.array([0.0, 0.0, -1.0]) + axis[2] * axis  # -z minus its component along the axis
    norm = float(np.linalg.norm(side))
    rim = radius * side / norm if norm > 1e-12 else np.zeros(3)  # an upright cylinder stands on its face centre
    return centre - half * np.sign(axis[2]) * axis + rim


def convex_hull(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Counter-clockwise convex hull of (K, 2) points (Andrew's monotone chain; collinear points dropped)."""
    pts = sorted({(float(x), float(y)) for x, y in points})

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def chain(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2 and cross(out[-2], out[-1], p) <= COLLINEAR_TOL:
                out.pop()
            out.append(p)
        return out

    if len(pts) < 3:
        return np.array(pts, dtype=float).reshape(-1, 2)
    lower, upper = chain(pts), chain(pts[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def contact_geometry(robot: Robot) -> ContactGeometry:
    """The drive wheels' and casters' ground contacts of ``robot`` and its support polygon.

    Raises :class:`ContactError` when the contacts do not span a polygon (a robot without casters).
    """
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    names, points = [], []
    for wheel in robot.wheels:
        centre = data.oMi[model.getJointId(wheel.joint)].translation
        names.append(wheel.joint)
        points.append(centre - np.array([0.0, 0.0, wheel.radius]))
    ground = float(np.mean([p[2] for p in points]))
    tree = parse_tree(robot.urdf, robot.source)
    for link in tree.links:
        if not model.existFrame(link.name, pin.FrameType.BODY):
            continue
        frame = model.frames[model.getFrameId(link.name, pin.FrameType.BODY)]
        if frame.parentJoint != 1:  # not carried rigidly by the platform (arm links, the drive wheels)
            continue
        lowest = None
        for geom in link.collisions:
            if geom.kind not in ("sphere", "cylinder") or geom.radius is None:
                continue
            local = pin.SE3(np.asarray(geom.origin, dtype=float))
            kind, size = geom.kind, (geom.radius, geom.length or 0.0)
            point = _lowest_point(kind, (float(size[0]), float(size[1])), data.oMf[model.getFrameId(link.name)] * local)
            if abs(point[2] - ground) <= CONTACT_TOL and (lowest is None or point[2] < lowest[2]):
                lowest = point
        if lowest is not None:
            names.append(link.name)
            points.append(np.array([lowest[0], lowest[1], ground]))
    pts = np.array(points)
    polygon = convex_hull(pts[:, :2])
    if len(polygon) < 3:
        raise ContactError(
            f"{robot.name} touches the ground at {len(names)} collinear points ({', '.join(names)}): no support "
            "polygon; give its casters collision spheres or cylinders that reach the ground"
        )
    return ContactGeometry(tuple(names), pts, ground, (0, 1), polygon)


def signed_distance(points: NDArray[np.float64], polygon: NDArray[np.float64]) -> NDArray[np.float64]:
    """Signed distance [m] of (N, 2) points to the boundary of a convex counter-clockwise polygon (P, 2).

    Positive inside (the distance to the nearest edge), negative outside
    (minus the Euclidean distance to the polygon).
    """
    p = np.asarray(points, dtype=float)[:, None, :]  # (N, 1, 2)
    a = polygon[None, :, :]
    edge = np.roll(polygon, -1, axis=0)[None, :, :] - a  # (1, P, 2)
    length = np.linalg.norm(edge, axis=-1)
    rel = p - a
    inward = (edge[..., 0] * rel[..., 1] - edge[..., 1] * rel[..., 0]) / length  # > 0 left of the edge: inside
    inside = np.all(inward >= 0.0, axis=1)
    s = np.clip(np.sum(rel * edge, axis=-1) / length**2, 0.0, 1.0)
    gap = np.min(np.linalg.norm(rel - s[..., None] * edge, axis=-1), axis=1)
    return np.where(inside, np.min(inward, axis=1), -gap)
