"""Find a differential drive in a URDF: two driven wheels, their radius, track and sides.

The wheel rule (unless the wheels are named): the driven wheels are the
coaxial pair of ``continuous`` joints

- whose axes are horizontal and lateral in the root link's frame (all joints at 0),
- that are not below a revolute or continuous joint (a caster's wheel turns
  below its swivel: it is a caster, not a driven wheel),
- whose link has a round shape about the axle (collision geometry first,
  visual geometry when the link has none): a coaxial cylinder, a sphere
  centred on the axle, a box centred on it, or a mesh,
- one on each side of the root link's x axis,
- lowest to the ground (the lowest point of the pair is the lowest of all pairs).

Every other candidate wheel that reaches the same ground plane (within
:data:`GROUND_TOL`) is a third driven wheel: a skid-steer or mecanum base,
which is not a differential drive (:mod:`mobman.robot.bases` finds such bases
first and asks for their kind). The joints that
``<transmission>`` elements name are a hint: a chosen wheel without one is
named in a warning when other continuous joints have one.

The rolling radius is the shape's extent from the axle straight down
(:func:`wheel_shape`): a cylinder's or sphere's radius; a box's half height;
a mesh's largest distance from the axle (its circumradius: a faceted
cylinder's true radius) when the mesh is round, else (a box-shaped mesh) its
extent below the axle. The track is measured between the treads' centres
(the shape's middle along the axle), not the joint origins. Both can be given
(``wheel_radius``, ``track``).
"""

from __future__ import annotations

import math
import numbers
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.errors import MobmanWarning, RobotError
from mobman.robot.urdf_tree import Geometry, Joint, UrdfTree, ancestors, link_placements

AXIS_TOL = 1e-6  # |axis . y| must be within this of 1 (in the Pinocchio model)
CENTRE_TOL = 1e-6  # [m] the axle's midpoint must lie on the root frame's x axis
COAXIAL_TOL = 1e-4  # [m] a cylinder's, sphere's or box's centre must lie this close to the axle
PARALLEL_TOL = 1e-2  # [rad] and a cylinder's axis this close to the joint axis (URDFs write rpy="1.57 0 0")
HORIZONTAL_TOL = 1e-2  # [-] a candidate wheel's axis has |z| below this in the root frame (rpy="1.57" rounding)
PAIR_TOL = 1e-3  # [m] two wheels are coaxial when each one's centre lies this close to the other's axle
GROUND_TOL = 5e-3
"""[m] a wheel or a contact whose lowest point lies this close to the driven wheels' ground plane touches it."""
RADIUS_TOL = 1e-6  # [m] the two wheels' radii must agree to this
TRACK_MIN = 1e-3  # [m] the wheels must be at least this far apart sideways
ROUND_FRACTION = math.cos(math.pi / 8)
"""A mesh is round when its extent in each of the four directions across the axle (down, up, ahead, behind) is
at least this fraction of its circumradius: a regular polygon of 8 sides or more is."""
SQUARE_TOL = 0.05  # [-] a mesh that is not round is square when those four extents agree to this fraction
TREAD_BAND = 0.02  # [-] a mesh's tread: its vertices within this fraction of its circumradius from it

WHEELS_HINT = "name them with --wheels LEFT RIGHT (scenario key wheels = [LEFT, RIGHT])"


@dataclass(frozen=True)
class WheelShape:
    """A wheel link's rolling shape.

    Attributes:
        radius: rolling radius: the extent from the axle straight down [m].
        source: where it came from ("collision cylinder", "visual mesh (circumradius)", ...).
        tread: the tread's centre along the joint axis, from the joint origin [m].
        guessed: True when the shape is not round or is a visual one (the collision geometry says nothing).
    """

    radius: float
    source: str
    tread: float
    guessed: bool


@dataclass(frozen=True)
class DriveGeometry:
    """left, right: joint names; radius [m], track [m] and where they came from; axle_x: the axle midpoint's x [m]."""

    left: str
    right: str
    radius: float
    radius_source: str
    track: float
    axle_x: float
    track_source: str = "joint origins"


def _distance_to_axle(points: NDArray[np.float64], axis: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distances [m] of points (n, 3) from the line through the link origin along ``axis``."""
    along = points @ axis
    return np.linalg.norm(points - along[:, None] * axis, axis=1)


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


def mesh_vertices(geom: Geometry, package_dirs: Sequence[str], base: Path | None, source: str) -> NDArray[np.float64]:
    """A mesh shape's vertices (n, 3) in its link's frame [m]: scaled and placed by its origin.

    An STL file is read by :mod:`mobman.robot.stl` (trimesh's vertices, without importing it); other formats,
    and a file that does not read as STL, by trimesh."""
    from mobman.robot.stl import merged_vertices, stl_vertices

    path = resolve_mesh(str(geom.filename), package_dirs, base, source)
    raw = stl_vertices(path) if path.suffix.lower() == ".stl" else None
    if raw is not None:
        vertices = merged_vertices(raw)
    else:
        vertices = _trimesh_vertices(path, source)
    if vertices.ndim != 2 or len(vertices) == 0:
        raise RobotError(f"{source}: mesh {path} has no vertices")
    return (vertices * np.asarray(geom.scale)) @ geom.origin[:3, :3].T + geom.origin[:3, 3]


def _trimesh_vertices(path: Path, source: str) -> NDArray[np.float64]:
    import trimesh  # heavy (0.3-1 s): only for a mesh that is not STL

    try:
        mesh: Any = trimesh.load(str(path), force="mesh")
        return np.asarray(mesh.vertices, dtype=float)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise RobotError(
            f"{source}: mesh {path} does not load: {str(exc).splitlines()[0] if str(exc) else exc}"
        ) from exc


def _across(axis: NDArray[np.float64], down: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """Down, up, ahead and behind across the axle: ``down`` made perpendicular to ``axis``, and the normal to both."""
    d = down - (down @ axis) * axis
    d = d / np.linalg.norm(d)
    side = np.cross(axis, d)
    return [d, -d, side, -side]


def _primitive(geom: Geometry, axis: NDArray[np.float64], down: NDArray[np.float64]) -> tuple[float, float] | None:
    """(radius, tread) of a cylinder coaxial with the axle, a sphere or box centred on it; else None."""
    centre = geom.origin[:3, 3]
    if _distance_to_axle(centre[None], axis)[0] > COAXIAL_TOL:
        return None
    tread = float(centre @ axis)
    if geom.kind == "cylinder" and geom.radius:
        if np.linalg.norm(np.cross(geom.origin[:3, 2], axis)) <= PARALLEL_TOL:
            return geom.radius, tread
    elif geom.kind == "sphere" and geom.radius:
        return geom.radius, tread
    elif geom.kind == "box" and geom.size is not None and min(geom.size) > 0:
        edges = geom.origin[:3, :3]
        if max(abs(edges[:, i] @ axis) for i in range(3)) >= 1.0 - PARALLEL_TOL:  # one edge along the axle
            d = _across(axis, down)[0]
            return float(sum(abs(edges[:, i] @ d) * geom.size[i] / 2 for i in range(3))), tread
    return None


def _mesh_shape(points: NDArray[np.float64], axis: NDArray[np.float64], down: NDArray[np.float64]):  # noqa: ANN202
    """(radius, tread, round) of a mesh's vertices (link frame), or None when it is neither round nor square."""
    distance = _distance_to_axle(points, axis)
    circumradius = float(np.max(distance))
    if not circumradius > 0:
        return None
    extents = [float(np.max(points @ d)) for d in _across(axis, down)]
    along = points @ axis
    if min(extents) >= ROUND_FRACTION * circumradius:
        rim = along[distance >= (1.0 - TREAD_BAND) * circumradius]
        return circumradius, float(rim.min() + rim.max()) / 2, True
    if max(extents) - min(extents) <= SQUARE_TOL * max(extents):
        d = _across(axis, down)[0]
        bottom = along[points @ d >= (1.0 - TREAD_BAND) * extents[0]]
        return extents[0], float(bottom.min() + bottom.max()) / 2, False
    return None


def wheel_shape(
    tree: UrdfTree,
    joint: Joint,
    rotation: NDArray[np.float64],
    package_dirs: Sequence[str] = (),
    base: Path | None = None,
    source: str = "URDF",
) -> WheelShape | None:
    """The rolling shape of the wheel on ``joint`` (its link turned by ``rotation`` in the root frame), or None.

    Collision shapes first, then visual ones; of a group's round shapes the largest. A mesh that cannot be
    read is a :class:`RobotError` naming it.
    """
    link = tree.link(joint.child)
    axis = joint.axis
    down = rotation.T @ np.array([0.0, 0.0, -1.0])
    if np.linalg.norm(down - (down @ axis) * axis) < 1e-6:
        return None  # a vertical axle: not a wheel on the ground
    for group, shapes in (("collision", link.collisions), ("visual", link.visuals)):
        found = []
        for g in shapes:
            if g.kind == "mesh" and g.filename:
                shape = _mesh_shape(mesh_vertices(g, package_dirs, base, source), axis, down)
                if shape is not None:
                    radius, tread, is_round = shape
                    how = "circumradius about the axle" if is_round else "not round: its extent below the axle"
                    found.append(WheelShape(radius, f"{group} mesh ({how})", tread, not is_round))
            elif (primitive := _primitive(g, axis, down)) is not None:
                how = " (half its height below the axle)" if g.kind == "box" else ""
                found.append(WheelShape(primitive[0], f"{group} {g.kind}{how}", primitive[1], g.kind == "box"))
        if found:
            best = max(found, key=lambda s: s.radius)
            if group == "visual":
                return WheelShape(best.radius, f"{best.source}; guessed: the link has no collision shape",
                                  best.tread, True)  # fmt: skip
            return best
        if shapes:
            return None  # collision shapes that are not round: not a wheel, whatever its visuals look like
    return None


@dataclass(frozen=True)
class _Candidate:
    joint: Joint
    centre: NDArray[np.float64]  # the joint origin in the root frame [m]
    axis: NDArray[np.float64]  # the joint axis in the root frame
    shape: WheelShape

    @property
    def lowest(self) -> float:
        return float(self.centre[2] - self.shape.radius)

    @property
    def tread_y(self) -> float:
        return float(self.centre[1] + self.axis[1] * self.shape.tread)


def _coaxial(a: _Candidate, b: _Candidate) -> bool:
    if np.linalg.norm(np.cross(a.axis, b.axis)) > PARALLEL_TOL:
        return False
    return all(_distance_to_axle((q.centre - p.centre)[None], p.axis)[0] <= PAIR_TOL for p, q in ((a, b), (b, a)))


def _candidates(
    tree: UrdfTree, source: str, package_dirs: Sequence[str], base: Path | None
) -> tuple[list[_Candidate], list[str]]:
    """Continuous joints that could be driven wheels, and one reason for each continuous joint that cannot."""
    placements = link_placements(tree)
    out, rejected = [], []
    for joint in tree.joints:
        if joint.type != "continuous":
            continue
        placement = placements[joint.child]
        axis = placement[:3, :3] @ joint.axis
        swivel = next((j.name for j in ancestors(tree, joint.name) if j.type in ("revolute", "continuous")), None)
        if swivel is not None:
            rejected.append(f"{joint.name} (below the rotating joint {swivel}: a caster's wheel or an arm joint)")
            continue
        if abs(axis[2]) > HORIZONTAL_TOL or abs(axis[1]) < 1.0 - HORIZONTAL_TOL:
            rejected.append(f"{joint.name} (axis {np.round(axis, 3).tolist()} is not lateral)")
            continue
        try:
            shape = wheel_shape(tree, joint, placement[:3, :3], package_dirs, base, source)
        except RobotError as exc:
            rejected.append(f"{joint.name} ({str(exc).split(': ', 1)[-1]})")
            continue
        if shape is None:
            rejected.append(f"{joint.name} (no round shape about its axis)")
            continue
        out.append(_Candidate(joint, placement[:3, 3], axis, shape))
    return out, rejected


def find_wheels(
    tree: UrdfTree, source: str, package_dirs: Sequence[str] = (), base: Path | None = None
) -> tuple[str, str]:
    """The driven wheels' joint names by the wheel rule (see the module), or a one-line :class:`RobotError`."""
    candidates, rejected = _candidates(tree, source, package_dirs, base)
    pairs = [(a, b) for i, a in enumerate(candidates) for b in candidates[i + 1 :]
             if _coaxial(a, b) and a.tread_y * b.tread_y < 0]  # fmt: skip
    if not pairs:
        listed = ", ".join(f"{c.joint.name} (y={c.centre[1]:.4g} m, z={c.centre[2]:.4g} m)" for c in candidates)
        others = f"; not wheels: {', '.join(rejected)}" if rejected else ""
        fixed = _not_continuous(tree)
        hint = "; make them continuous in a copy of the URDF (naming them does not: --wheels needs continuous joints)"
        raise RobotError(
            f"{source}: no coaxial pair of wheels on either side of the base (continuous joints with a lateral axis "
            f"and a round shape: {listed or 'none'}{others}){fixed}{_not_z_up(tree)}"
            + (hint if fixed and not candidates else f"; {WHEELS_HINT}")
        )
    low = min(min(a.lowest, b.lowest) for a, b in pairs)
    touching = [c for c in candidates if c.lowest <= low + GROUND_TOL]
    if len(touching) > 2:
        names = ", ".join(c.joint.name for c in touching)
        raise RobotError(
            f"{source}: {len(touching)} wheels touch the ground and none is a caster ({names}): a skid-steer or "
            "mecanum base, not a differential drive (two driven wheels and casters or support points); name it "
            'with base = "mecanum" or base = "skid_steer" (--base mecanum | skid_steer)'
        )
    a, b = min(pairs, key=lambda p: min(p[0].lowest, p[1].lowest))
    transmitted = [j.name for j in tree.joints if j.type == "continuous" and j.name in tree.transmitted
                   and not any(a.type in ("revolute", "continuous", "prismatic") for a in ancestors(tree, j.name))]
    # (a continuous joint an arm carries, LoCoBot's gripper, is no wheel the transmissions could mean)
    missing = [c.joint.name for c in (a, b) if c.joint.name not in tree.transmitted]
    if transmitted and missing:
        warnings.warn(
            f"{source}: the driven wheels found, {a.joint.name} and {b.joint.name}, are the lowest coaxial pair, but "
            f"the URDF's transmissions name {', '.join(transmitted)} and not {', '.join(missing)}",
            MobmanWarning,
            stacklevel=3,
        )
    return a.joint.name, b.joint.name


def _not_continuous(tree: UrdfTree) -> str:
    """Joints named like wheels that are not continuous (Neobotix's MP-400 fixes its wheels, MPO-700 makes them
    revolute within +-1e16 rad), said where no wheel is found: naming them would not help."""
    named = [
        f"{j.name} ({j.type})"
        for j in tree.joints
        if j.type != "continuous" and "wheel" in f"{j.name} {j.child}".lower()
    ]
    if not named:
        return ""
    listed = ", ".join(named[:6]) + (f" and {len(named) - 6} more" if len(named) > 6 else "")
    return f"; joints named as wheels are not continuous: {listed}: a wheel mobman drives is a continuous joint"


def _not_z_up(tree: UrdfTree) -> str:
    """A hint where every continuous joint on the base turns about the root frame's vertical: a CAD export whose
    root link has y (or x) up, as AgileX's Ranger Mini v2 (mobman takes the root link's z as up)."""
    placements = link_placements(tree)
    on_base = [j for j in tree.joints if j.type == "continuous"
               and not any(a.type != "fixed" for a in ancestors(tree, j.name))]  # fmt: skip
    vertical = [j for j in on_base if abs((placements[j.child][:3, :3] @ j.axis)[2]) > 1.0 - HORIZONTAL_TOL]
    carrying = {a.name for j in tree.joints if j.type != "fixed" for a in ancestors(tree, j.name)}
    if len(vertical) < 2 or len(vertical) != len(on_base) or any(j.name in carrying for j in vertical):
        return ""  # caster swivels carry their wheels: those turn about z
    return (
        f"; every continuous joint on the base turns about the root link's z ({', '.join(j.name for j in vertical)}): "
        "mobman takes that z as up; is the root link's frame turned (a CAD export with y up)?"
    )


def wheel_names(
    tree: UrdfTree,
    source: str,
    wheels: Sequence[str] | None,
    package_dirs: Sequence[str] = (),
    base: Path | None = None,
) -> tuple[str, str]:
    """The two driven wheels' joint names: ``wheels`` checked, or found by the wheel rule."""
    if wheels is None:
        return find_wheels(tree, source, package_dirs, base)
    continuous = [j.name for j in tree.joints if j.type == "continuous"]
    names = list(wheels)
    if len(names) != 2 or len(set(names)) != 2:
        raise RobotError(f"{source}: name exactly two driven wheels (left, right), two different joints, got {names}")
    for name in names:
        joint = tree.joint(name)
        if joint is None:
            raise RobotError(f"{source} has no joint named {name!r} (continuous joints: {continuous})")
        if joint.type != "continuous":
            raise RobotError(f"{source}: wheel joint {name!r} is {joint.type}, not continuous")
    return names[0], names[1]


def _joint(tree: UrdfTree, name: str, source: str) -> Joint:
    joint = tree.joint(name)
    if joint is None:
        raise RobotError(f"{source} has no joint named {name!r}")
    return joint


def _positive(value: Any, key: str) -> float:
    number = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if not (number and math.isfinite(value) and float(value) > 0):
        raise RobotError(f"{key} must be a positive number of metres, got {value!r}")
    return float(value)


def find_drive(
    tree: UrdfTree,
    model: pin.Model,
    q_ref: NDArray[np.float64],
    source: str,
    names: tuple[str, str],
    radius: float | None = None,
    package_dirs: Sequence[str] = (),
    base: Path | None = None,
    track: float | None = None,
) -> DriveGeometry:
    """Radius, sides, track and axle position of the wheels ``names`` on ``model`` at configuration ``q_ref``.

    ``radius`` and ``track`` [m], when given, replace what the shapes give.
    """
    data = model.createData()
    pin.forwardKinematics(model, data, q_ref)
    shapes: list[WheelShape | None] = []
    centres, axes = [], []
    for name in names:
        joint = _joint(tree, name, source)
        placement = data.oMi[model.getJointId(name)]
        centres.append(placement.translation.copy())
        axis = placement.rotation @ joint.axis
        axes.append(axis)
        if abs(abs(axis[1]) - 1.0) > AXIS_TOL:
            raise RobotError(
                f"{source}: wheel {name!r} turns about {axis.round(6).tolist()} in the root frame, not sideways"
            )
        if axis[1] < 0:
            raise RobotError(
                f"{source}: wheel {name!r} has its axis along -y: a positive rate would roll backwards; mobman's "
                "differential drive needs both wheels' axes along +y in the root frame (turn its <axis> in a copy of "
                "the URDF: the rates and torques of that wheel change sign)"
            )
        shapes.append(None if radius is not None and track is not None
                      else wheel_shape(tree, joint, placement.rotation, package_dirs, base, source))  # fmt: skip
    if radius is not None:
        radii = [(_positive(radius, "wheel_radius"), "given (wheel_radius)")] * 2
    else:
        radii = []
        for name, shape in zip(names, shapes):
            if shape is None:
                raise RobotError(
                    f"{source}: wheel {name!r}: its link {_joint(tree, name, source).child!r} has no cylinder, sphere, "
                    "box or round mesh about the axle to give a radius; give it with wheel_radius= (--wheel-radius)"
                )
            radii.append((shape.radius, shape.source))
        if abs(radii[0][0] - radii[1][0]) > RADIUS_TOL:
            raise RobotError(
                f"{source}: wheels of different radii ({radii[0][0]:.6g} m and {radii[1][0]:.6g} m) are not "
                "supported; give one with wheel_radius= (--wheel-radius)"
            )
    treads = [c + a * (s.tread if s is not None else 0.0) for c, a, s in zip(centres, axes, shapes)]
    left, right = (0, 1) if treads[0][1] > treads[1][1] else (1, 0)
    if track is not None:
        value_track, track_source = _positive(track, "track"), "given (track)"
    else:
        value_track = float(abs(treads[0][1] - treads[1][1]))
        offsets = [abs(s.tread) for s in shapes if s is not None]
        if shapes[0] is None or shapes[1] is None:
            track_source = "between the joint origins: the wheels have no shape"
        else:
            track_source = f"between the treads' centres, {shapes[0].source.split(' (')[0].split(';')[0]}"
            if max(offsets) > 1e-9:
                track_source += f", {max(offsets) * 1e3:.1f} mm from the joint origins along the axle"
    if value_track < TRACK_MIN:
        raise RobotError(
            f"{source}: wheels {names[0]!r} and {names[1]!r} are {value_track:.3g} m apart sideways: a differential "
            f"drive needs a track (at least {TRACK_MIN:g} m)"
        )
    mid = (treads[0] + treads[1]) / 2 if track is None else (centres[0] + centres[1]) / 2
    if abs(mid[1]) > CENTRE_TOL:
        raise RobotError(
            f"{source}: the wheel axle's midpoint is at y={mid[1]:.6g} m: the root frame must be on the centre line"
        )
    value = (radii[0][0] + radii[1][0]) / 2
    how = radii[0][1] if radii[0][1] == radii[1][1] else f"{radii[0][1]}; {radii[1][1]}"
    return DriveGeometry(names[left], names[right], value, how, value_track, float(mid[0]), track_source)
