"""Find a differential drive in a URDF: two driven wheels, their radius, track and sides.

Driven wheels, unless named, are the ``continuous`` joints whose child link
carries a cylinder coaxial with the joint (collision geometry first, then
visual). Other continuous joints (caster swivels and caster wheels) are
locked, so casters are ignored as in the paper.

A wheel's radius, in this order:

1. given (``wheel_radius=``);
2. from the wheel link's collision shapes, else its visual shapes: a cylinder
   coaxial with the joint axis (its radius) or a sphere centred on the axle
   (its radius); the largest of them;
3. when that group has no such primitive: its meshes' extent about the axle,
   the largest distance of a vertex from the joint axis (trimesh loads the
   file, only in this case).

Sides and track are read from the Pinocchio model at its reference
configuration: the left wheel has the larger y in the root frame, and each
wheel's axis must be horizontal and lateral.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.errors import RobotError
from mobman.robot.urdf_tree import Geometry, Joint, UrdfTree

AXIS_TOL = 1e-6  # |axis . y| must be within this of 1
CENTRE_TOL = 1e-6  # [m] the axle's midpoint must lie on the root frame's x axis
COAXIAL_TOL = 1e-6  # [m] a cylinder's or sphere's centre must lie this close to the axle
PARALLEL_TOL = 1e-2  # [rad] and a cylinder's axis this close to the joint axis (URDFs write rpy="1.57 0 0")
RADIUS_TOL = 1e-6  # [m] the two wheels' radii must agree to this
TRACK_MIN = 1e-3  # [m] the wheels must be at least this far apart sideways


@dataclass(frozen=True)
class DriveGeometry:
    """left, right: joint names; radius [m] and where it came from; track [m]; axle_x: the axle midpoint's x [m]."""

    left: str
    right: str
    radius: float
    radius_source: str
    track: float
    axle_x: float


def _distance_to_axle(points: NDArray[np.float64], axis: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distances [m] of points (n, 3) from the line through the link origin along ``axis``."""
    along = points @ axis
    return np.linalg.norm(points - along[:, None] * axis, axis=1)


def _primitive_radius(geom: Geometry, axis: NDArray[np.float64]) -> float | None:
    """Radius of a cylinder coaxial with the axle or of a sphere centred on it, else None."""
    centre = geom.origin[:3, 3]
    if geom.radius is None or _distance_to_axle(centre[None], axis)[0] > COAXIAL_TOL:
        return None
    if geom.kind == "cylinder" and np.linalg.norm(np.cross(geom.origin[:3, 2], axis)) <= PARALLEL_TOL:
        return geom.radius
    if geom.kind == "sphere":
        return geom.radius
    return None


def resolve_mesh(filename: str, package_dirs: Sequence[str], base: Path | None, source: str = "URDF") -> Path:
    """The file a URDF mesh name refers to: package://, file://, absolute, or relative to the URDF's folder."""
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        for folder in package_dirs:
            candidate = Path(folder) / rest
            if candidate.is_file():
                return candidate
        raise RobotError(f"{source}: mesh {filename!r} is not found below any of {list(package_dirs)}")
    path = Path(filename[len("file://") :] if filename.startswith("file://") else filename)
    if not path.is_absolute() and base is not None:
        path = base / path
    if not path.is_file():
        raise RobotError(f"{source}: mesh {filename!r} is not found (looked at {path})")
    return path


def _mesh_extent(
    geom: Geometry, axis: NDArray[np.float64], package_dirs: Sequence[str], base: Path | None, source: str
) -> float:
    import trimesh  # heavy (about 1 s): only when a wheel's radius must come from a mesh

    path = resolve_mesh(str(geom.filename), package_dirs, base, source)
    try:
        mesh: Any = trimesh.load(str(path), force="mesh")
        vertices = np.asarray(mesh.vertices, dtype=float)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise RobotError(
            f"{source}: mesh {path} does not load: {str(exc).splitlines()[0] if str(exc) else exc}"
        ) from exc
    if vertices.ndim != 2 or len(vertices) == 0:
        raise RobotError(f"{source}: mesh {path} has no vertices")
    points = (vertices * np.asarray(geom.scale)) @ geom.origin[:3, :3].T + geom.origin[:3, 3]
    return float(np.max(_distance_to_axle(points, axis)))


def wheel_radius(
    tree: UrdfTree, joint: Joint, package_dirs: Sequence[str] = (), base: Path | None = None, source: str = "URDF"
) -> tuple[float, str] | None:
    """The radius [m] of the wheel on ``joint`` from its link's shapes and where it came from, or None."""
    link = tree.link(joint.child)
    for group, shapes in (("collision", link.collisions), ("visual", link.visuals)):
        found = [(r, g.kind) for g in shapes if (r := _primitive_radius(g, joint.axis)) is not None]
        if found:
            radius, kind = max(found)
            return radius, f"{group} {kind}"
        meshes = [g for g in shapes if g.kind == "mesh" and g.filename]
        if meshes:
            radius = max(_mesh_extent(g, joint.axis, package_dirs, base, source) for g in meshes)
            return radius, f"{group} mesh extent about the axle"
    return None


def _has_coaxial_cylinder(tree: UrdfTree, joint: Joint) -> bool:
    link = tree.link(joint.child)
    return any(g.kind == "cylinder" and _primitive_radius(g, joint.axis) for g in (*link.collisions, *link.visuals))


def _joint(tree: UrdfTree, name: str, source: str) -> Joint:
    joint = tree.joint(name)
    if joint is None:
        raise RobotError(f"{source} has no joint named {name!r}")
    return joint


def wheel_names(tree: UrdfTree, source: str, wheels: Sequence[str] | None) -> tuple[str, str]:
    """The two driven wheels' joint names: ``wheels`` checked, or found (continuous joints with a coaxial cylinder)."""
    continuous = [j.name for j in tree.joints if j.type == "continuous"]
    if wheels is not None:
        names = list(wheels)
        if len(names) != 2 or len(set(names)) != 2:
            raise RobotError(
                f"{source}: name exactly two driven wheels (left, right), two different joints, got {names}"
            )
        for name in names:
            joint = tree.joint(name)
            if joint is None:
                raise RobotError(f"{source} has no joint named {name!r} (continuous joints: {continuous})")
            if joint.type != "continuous":
                raise RobotError(f"{source}: wheel joint {name!r} is {joint.type}, not continuous")
        return names[0], names[1]
    found = [j.name for j in tree.joints if j.type == "continuous" and _has_coaxial_cylinder(tree, j)]
    if len(found) != 2:
        raise RobotError(
            f"{source} has {len(found)} driven wheels (continuous joints whose link is a cylinder about the joint "
            f"axis: {found}); a differential drive needs two: name them with wheels=(left, right)"
        )
    return found[0], found[1]


def find_drive(
    tree: UrdfTree,
    model: pin.Model,
    q_ref: NDArray[np.float64],
    source: str,
    names: tuple[str, str],
    radius: float | None = None,
    package_dirs: Sequence[str] = (),
    base: Path | None = None,
) -> DriveGeometry:
    """Radius, sides, track and axle position of the wheels ``names`` on ``model`` at configuration ``q_ref``."""
    if radius is not None:
        if not (
            isinstance(radius, numbers.Real) and not isinstance(radius, bool) and math.isfinite(radius) and radius > 0
        ):
            raise RobotError(f"wheel_radius must be a positive number of metres, got {radius!r}")
        radii = [(float(radius), "given (wheel_radius)")] * 2
    else:
        radii = []
        for name in names:
            joint = _joint(tree, name, source)
            found = wheel_radius(tree, joint, package_dirs, base, source)
            if found is None or not found[0] > 0:
                raise RobotError(
                    f"{source}: wheel {name!r}: its link {joint.child!r} has no cylinder or sphere about the axle "
                    "and no mesh to give a radius; give it with wheel_radius="
                )
            radii.append(found)
        if abs(radii[0][0] - radii[1][0]) > RADIUS_TOL:
            raise RobotError(
                f"{source}: wheels of different radii ({radii[0][0]:.6g} m and {radii[1][0]:.6g} m) are not "
                "supported; give one with wheel_radius="
            )
    data = model.createData()
    pin.forwardKinematics(model, data, q_ref)
    centres = []
    for name in names:
        joint = _joint(tree, name, source)
        placement = data.oMi[model.getJointId(name)]
        centres.append(placement.translation.copy())
        axis = placement.rotation @ joint.axis
        if abs(abs(axis[1]) - 1.0) > AXIS_TOL:
            raise RobotError(
                f"{source}: wheel {name!r} turns about {axis.round(6).tolist()} in the root frame, not sideways"
            )
        if axis[1] < 0:
            raise RobotError(f"{source}: wheel {name!r} has its axis along -y: a positive rate would roll backwards")
    left, right = (0, 1) if centres[0][1] > centres[1][1] else (1, 0)
    track = float(abs(centres[0][1] - centres[1][1]))
    if track < TRACK_MIN:
        raise RobotError(
            f"{source}: wheels {names[0]!r} and {names[1]!r} are {track:.3g} m apart sideways: a differential drive "
            f"needs a track (at least {TRACK_MIN:g} m)"
        )
    mid = (centres[0] + centres[1]) / 2
    if abs(mid[1]) > CENTRE_TOL:
        raise RobotError(
            f"{source}: the wheel axle's midpoint is at y={mid[1]:.6g} m: the root frame must be on the centre line"
        )
    value = (radii[0][0] + radii[1][0]) / 2
    how = radii[0][1] if radii[0][1] == radii[1][1] else f"{radii[0][1]}; {radii[1][1]}"
    return DriveGeometry(names[left], names[right], value, how, track, float(mid[0]))
