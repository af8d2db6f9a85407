"""Ground contacts of a robot from its URDF, the support polygon and signed distances to it.

Contacts are points on flat, rigid ground (world z up). The ground lies a
wheel radius below the drive wheels' centres (at the neutral
configuration). A drive wheel touches it straight below its centre, at its
tread (half the track from the axle's midpoint). The other contacts, unless
declared (``load_robot(contacts=...)``, a scenario's ``[ground] contacts``),
are the collision shapes carried by the platform (a link rigidly attached to
the root link, or through a locked joint such as a caster's swivel or wheel)
whose lowest point lies within :data:`CONTACT_TOL` of the ground, above it or
into it: spheres, cylinders, boxes and meshes (a mesh touches at each group
of its vertices near the ground, groups :data:`CLUSTER_GAP` apart). Each
contact is the centre of its shape's lowest points (those within
:data:`FLAT_BAND` of the lowest: a sphere's or a lying cylinder's lowest
point, a box's or an upright cylinder's bottom face centre), put on the
ground. Casters are taken at their neutral configuration and as
frictionless (a free swivel or a ball): they carry normal forces only. On a
base that is not a differential drive, the collision shapes carried by a
steering joint's link (HSR's ball casters ride on the turntable that carries
its drive wheels) are contacts too, turned by that joint at every sample
(:func:`carried_points`).

Points are expressed in the root link's frame (x ahead, y left), whose
origin is F; the planar root joint keeps that frame's z axis vertical, so the
support polygon is fixed in it.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.errors import MobmanError, MobmanWarning, RobotError, ScenarioError
from mobman.robot.robot import Robot
from mobman.robot.urdf_tree import Geometry, link_placements, parse_tree
from mobman.robot.wheels import GROUND_TOL, mesh_vertices

CONTACT_TOL = GROUND_TOL
"""[m] a collision shape whose lowest point is this close to the ground (above it or into it) touches it."""
ROUNDING = 1e-5
"""[m] slack on CONTACT_TOL: URDF lengths and mesh vertices are written to about 0.01 mm (Fetch's casters sit
5.000003 mm above the plane its wheel mesh gives)."""
FLAT_BAND = 1e-3
"""[m] a shape's lowest points: those this close to its lowest one (a flat bottom's face, a ball's bottom)."""
CLUSTER_GAP = 0.03
"""[m] a mesh's vertices near the ground farther apart than this (across the ground) are separate contacts."""
COLLINEAR_TOL = 1e-9
"""[m^2] twice the area below which three points count as collinear (hull construction)."""
LEVEL_TOL = 1e-9
"""A cylinder whose axis rises by less than this (its z component) is level: it touches along its bottom line."""


class ContactError(MobmanError, ValueError):
    """Contact analysis cannot be done as asked (no support polygon, bad friction coefficient...)."""


class DeclaredContactError(ScenarioError):
    """A ``[ground] contacts`` entry that cannot be a contact: a user's error, refused (never a skipped analysis)."""


@dataclass(frozen=True)
class ContactGeometry:
    """Where a robot touches the ground.

    Attributes:
        names: one per contact: the drive wheels' joint names, then each caster's link name.
        points: (K, 3) contact points in the root link's frame [m]; all at z = ``ground_z``.
        ground_z: height of the ground in the root link's frame [m] (world z of the ground too).
        drive: indices in ``names`` of the wheels that carry tangential forces: the left and right drive wheels of
            a differential drive, every wheel of another base (its first ``len(robot.wheels)`` contacts).
        polygon: (P, 2) support polygon, the convex hull of the points' (x, y), counter-clockwise [m].
        heights: (K,) each contact shape's lowest point above the ground [m] (negative: into it; 0 for wheels
            and declared points).
        sources: one per contact: how it was found ("drive wheel", "collision sphere", "declared point"...).
        trails: one per contact: on a differential drive, how far a passive caster's contact lies from its
            swivel's axis [m] (0 for the others): taken at swivel 0, it may lie that far elsewhere as the caster
            turns (:func:`caster_note`).
        notes: what the contacts may miss, one line each (a link whose collision mesh is not found is left out):
            every verdict and summary on these contacts says them (:func:`left_out_note`).
        carriers: one per contact: the steering joint whose link carries it (its point above is at that joint's
            angle 0 and turns with it: :func:`carried_points`), or None: fixed in the root frame (the wheels have
            their own frames: :mod:`mobman.analysis.contact.wheels`). Empty: none is carried.
    """

    names: tuple[str, ...]
    points: NDArray[np.float64]
    ground_z: float
    drive: tuple[int, ...]
    polygon: NDArray[np.float64]
    heights: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    sources: tuple[str, ...] = ()
    trails: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    notes: tuple[str, ...] = ()
    carriers: tuple[str | None, ...] = ()


TRAIL_TOL = 1e-3
"""[m] a caster whose contact lies farther than this from its swivel's axis is said to be taken at swivel 0."""


def _swivel_trail(robot: Robot, tree, placements: dict[str, NDArray[np.float64]], link: str,  # noqa: ANN001
                  point: NDArray[np.float64]) -> float:  # fmt: skip
    """How far ``point`` (root frame, swivels at 0) lies across the axis of the locked caster swivel that carries
    ``link`` [m]; 0 when no such swivel does."""
    kinds = dict(robot.joint_kinds)
    by_child = {j.child: j for j in tree.joints}
    at = link.split("[")[0]
    while at in by_child:
        joint = by_child[at]
        if joint.type in ("revolute", "continuous") and kinds.get(joint.name) == "locked caster":
            place = placements[joint.parent] @ joint.origin
            axis = place[:3, :3] @ (joint.axis / np.linalg.norm(joint.axis))
            if abs(axis[2]) < 0.9:  # not a swivel (a caster's wheel spin): keep looking up
                at = joint.parent
                continue
            d = point - place[:3, 3]
            return float(np.linalg.norm(d - (d @ axis) * axis))
        at = joint.parent
    return 0.0


def caster_note(geometry: ContactGeometry) -> str | None:
    """A summary line when passive casters of a differential drive trail their swivel (their angles are not
    computed: the polygon takes them at swivel 0), else None."""
    far = [(name, d) for name, d in zip(geometry.names, geometry.trails) if d > TRAIL_TOL]
    if not far:
        return None
    worst = max(d for _, d in far)
    listed = ", ".join(f"{name} {d * 1e3:.0f} mm" for name, d in far)
    return (f"casters taken at swivel 0 (their angles are not computed): their contacts trail their swivel axes "
            f"({listed}), so the support polygon's corners, and the tip-over margin, may be off by up to "
            f"{worst:.3g} m as they turn")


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
    # A tilted cylinder touches at the rim of its lower face; a level one (a wheel: rpy pi/2 leaves cos(pi/2) =
    # 6e-17 in its axis) along its whole bottom line, whose middle is the contact, not one end.
    tilt = axis[2] if abs(axis[2]) > LEVEL_TOL else 0.0
    return centre - half * np.sign(tilt) * axis + rim


def _lowest_of(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """The centre (x, y) of the points within FLAT_BAND of the lowest, at the lowest z."""
    z = float(np.min(points[:, 2]))
    low = points[points[:, 2] <= z + FLAT_BAND]
    return np.array([*np.mean(low[:, :2], axis=0), z])


def _clusters(points: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """``points`` in groups whose members are chained across the ground by steps under CLUSTER_GAP."""
    label = np.full(len(points), -1)
    groups: list[NDArray[np.float64]] = []
    for i in range(len(points)):
        if label[i] >= 0:
            continue
        label[i], stack = len(groups), [i]
        while stack:
            k = stack.pop()
            near = np.flatnonzero((np.linalg.norm(points[:, :2] - points[k, :2], axis=1) < CLUSTER_GAP) & (label < 0))
            label[near] = len(groups)
            stack.extend(near.tolist())
        groups.append(points[label == len(groups)])
    return groups


def _box_corners(size: tuple[float, float, float], placement: pin.SE3) -> NDArray[np.float64]:
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    local = signs * np.asarray(size) / 2.0
    return local @ placement.rotation.T + placement.translation


def _shape_contacts(
    geom: Geometry, placement: pin.SE3, robot: Robot, ground: float, tol: float
) -> list[tuple[NDArray[np.float64], str]]:
    """The contacts (lowest-region centre in the root frame, kind) of one collision shape within ``tol`` of the
    ground (``tol`` = inf: the shape's lowest region whatever its height)."""
    if geom.kind in ("sphere", "cylinder") and geom.radius:
        found = [(_lowest_point(geom.kind, (geom.radius, geom.length or 0.0), placement), geom.kind)]
    elif geom.kind == "box" and geom.size is not None:
        found = [(_lowest_of(_box_corners(geom.size, placement)), "box")]
    elif geom.kind == "mesh" and geom.filename:
        base = Path(robot.source).parent if Path(robot.source).is_file() else None
        local = mesh_vertices(replace_origin(geom), robot.package_dirs, base, robot.source)
        points = local @ placement.rotation.T + placement.translation
        near = points[points[:, 2] <= ground + tol + ROUNDING] if np.isfinite(tol) else points
        groups = _clusters(near) if np.isfinite(tol) else [near]
        found = [(_lowest_of(g), "mesh") for g in groups if len(g)]
    else:
        return []
    return [(p, kind) for p, kind in found if abs(p[2] - ground) <= tol + ROUNDING]


def replace_origin(geom: Geometry) -> Geometry:
    """``geom`` with an identity origin (its placement is applied by the caller)."""
    return Geometry(geom.kind, np.eye(4), geom.radius, geom.length, geom.filename, geom.scale, geom.size)


def _link_contacts(robot: Robot, model: pin.Model, data: pin.Data, tree, link, ground: float, tol: float,  # noqa: ANN001
                   missing: list[tuple[str, str]]):  # fmt: skip  # noqa: ANN202
    """A platform link's contacts as (name, point, height, source); a collision mesh that cannot be read is added
    to ``missing`` as (link, why) and left out."""
    frame = data.oMf[model.getFrameId(link.name, pin.FrameType.BODY)]
    found = []
    for geom in link.collisions:
        try:
            found += _shape_contacts(geom, frame * pin.SE3(np.asarray(geom.origin, dtype=float)), robot, ground, tol)
        except RobotError as exc:
            why = "not found" if " is not found" in str(exc) else str(exc).split(": ", 1)[-1]
            missing.append((link.name, f"{Path(str(geom.filename)).name}: {why}"))
    if not np.isfinite(tol) and found:  # a declared link: its lowest shape only
        found = [min(found, key=lambda f: f[0][2])]
    return [(link.name if len(found) == 1 else f"{link.name}[{i + 1}]", p, float(p[2] - ground), f"collision {kind}")
            for i, (p, kind) in enumerate(found)]  # fmt: skip


def left_out_note(missing: list[tuple[str, str]]) -> str | None:
    """The line that says which platform links the contacts leave out (their collision mesh cannot be read), or
    None: their shapes may touch the ground, so the support polygon and the tip-over margin may miss contacts."""
    if not missing:
        return None
    listed = "; ".join(f"{link!r} ({why})" for link, why in missing)
    return (f"ground contacts: {len(missing)} collision mesh{'es' if len(missing) > 1 else ''} of the platform "
            f"cannot be read, so {'their links are' if len(missing) > 1 else 'its link is'} left out of the "
            f"support polygon and the tip-over margin may miss a contact: {listed}; put the meshes where the "
            "URDF's paths lead, or declare the contacts ([ground] contacts)")  # fmt: skip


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


def _carried_links(robot: Robot, model: pin.Model, tree) -> dict[str, str]:  # noqa: ANN001
    """On a base that is not a differential drive: the links a steering joint turns (its link, and the links fixed
    or locked below it, not its wheels), each with that joint's name."""
    if robot.is_differential or robot.base is None:
        return {}
    steering = {model.getJointId(name): name for name in robot.base.steering_joints}
    carried = {}
    for link in tree.links:
        if model.existFrame(link.name, pin.FrameType.BODY):
            parent = model.frames[model.getFrameId(link.name, pin.FrameType.BODY)].parentJoint
            if parent in steering:
                carried[link.name] = steering[parent]
    return carried


def carried_points(
    robot: Robot, geom: ContactGeometry, q: NDArray[np.float64]
) -> tuple[list[int], NDArray[np.float64]]:
    """The contacts a steering joint turns (``geom.carriers``): their indices and their (N, C, 2) points in the root
    frame at full-model configurations ``q`` (N, nq), by forward kinematics (a steering axis is vertical: the point
    stays on the ground)."""
    index = [k for k, joint in enumerate(geom.carriers) if joint is not None]
    out = np.empty((len(q), len(index), 2))
    if not index:
        return index, out
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    joints = [model.getJointId(str(geom.carriers[k])) for k in index]
    local = [data.oMi[j].actInv(geom.points[k]) for j, k in zip(joints, index)]  # at neutral the root is the world
    root = model.getJointId("root_joint")
    for i in range(len(q)):
        pin.forwardKinematics(model, data, q[i])
        base = data.oMi[root]
        for c, (j, point) in enumerate(zip(joints, local)):
            out[i, c] = (base.rotation.T @ (data.oMi[j].act(point) - base.translation))[:2]
    return index, out


def contact_geometry(robot: Robot) -> ContactGeometry:
    """The drive wheels' and the other ground contacts of ``robot`` and its support polygon.

    Raises :class:`ContactError` when the contacts do not span a polygon (a robot without casters), or when a
    declared contact names a link that is not on the platform or has no collision shape.
    """
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    centres = [data.oMi[model.getJointId(w.joint)].translation for w in robot.wheels]
    mid_y = (centres[0][1] + centres[1][1]) / 2.0
    names, points, heights, sources = [], [], [], []
    for side, (wheel, centre) in enumerate(zip(robot.wheels, centres)):
        names.append(wheel.joint)
        if robot.is_differential:
            points.append(np.array([centre[0], mid_y + (0.5 - side) * robot.track, centre[2] - wheel.radius]))
        else:  # every wheel of another base below its centre, steering and swivels at 0
            points.append(np.array([centre[0], centre[1], centre[2] - wheel.radius]))
        heights.append(0.0)
        sources.append("drive wheel" if robot.is_differential else "wheel")
    ground = float(np.mean([p[2] for p in points]))
    tree = parse_tree(robot.urdf, robot.source)
    platform = {
        link.name: link
        for link in tree.links
        if model.existFrame(link.name, pin.FrameType.BODY)
        and model.frames[model.getFrameId(link.name, pin.FrameType.BODY)].parentJoint == 1
    }  # links carried rigidly by the platform (not arm links, not the drive wheels)
    carried = _carried_links(robot, model, tree)
    links = {link.name: link for link in tree.links if link.name in platform or link.name in carried}
    turned = ", turned by {!r}"
    missing: list[tuple[str, str]] = []
    found: list[tuple[str, NDArray[np.float64], float, str, str | None]] = []
    if robot.contacts is None:
        for link in links.values():
            by = carried.get(link.name)
            listed = _link_contacts(robot, model, data, tree, link, ground, CONTACT_TOL, missing)
            found += [(n, p, h, how + ("" if by is None else turned.format(by)), by) for n, p, h, how in listed]
    else:
        for i, item in enumerate(robot.contacts):
            if isinstance(item, str):
                if item not in links:
                    where = "is not a link" if not any(lk.name == item for lk in tree.links) else "does not ride on "
                    raise DeclaredContactError(
                        f"[ground] contacts: {item!r} {where}{'the platform' if 'ride' in where else ''}"
                    )
                unread: list[tuple[str, str]] = []
                listed = _link_contacts(robot, model, data, tree, links[item], ground, np.inf, unread)
                if not listed:
                    why = f" (its collision mesh {unread[0][1]})" if unread else ""
                    raise DeclaredContactError(
                        f"[ground] contacts: {item!r} has no collision shape to touch the ground with{why}"
                    )
                name, point, height, how = listed[0]
                by = carried.get(item)
                found.append((item, point, height, f"declared link ({how})" + ("" if by is None else turned.format(by)),
                              by))  # fmt: skip
            else:
                found.append((f"point[{i + 1}]", np.array([item[0], item[1], ground]), 0.0, "declared point", None))
    for name, point, height, how, _ in found:
        names.append(name)
        points.append(np.array([point[0], point[1], ground]))
        heights.append(height)
        sources.append(how)
    carriers = (None,) * len(robot.wheels) + tuple(by for *_, by in found) if any(f[4] for f in found) else ()
    pts = np.array(points)
    polygon = convex_hull(pts[:, :2])
    note = left_out_note(missing)
    if len(polygon) < 3:
        raise ContactError(
            f"{robot.name} touches the ground at {len(names)} collinear points ({', '.join(names)}): no support "
            f"polygon; give its casters collision shapes within {CONTACT_TOL * 1e3:g} mm of the ground, or declare "
            "them ([ground] contacts = [link names or [x, y] points])" + ("" if note is None else f"; {note}")
        )
    drive = tuple(range(len(robot.wheels)))
    trails = np.zeros(len(names))
    if robot.is_differential and any(kind == "locked caster" for _, kind in robot.joint_kinds):
        placements = link_placements(tree)
        for k, (name, point) in enumerate(zip(names, pts)):
            if k >= len(robot.wheels) and sources[k] != "declared point":
                trails[k] = _swivel_trail(robot, tree, placements, name, point)
    return ContactGeometry(tuple(names), pts, ground, drive, polygon, np.array(heights), tuple(sources), trails,
                           () if note is None else (note,), carriers)  # fmt: skip


def contact_info(robot: Robot) -> list[str]:
    """``mobman info``'s lines on the ground contacts: each with its point, height and source, or why none."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            geom = contact_geometry(robot)
    except ContactError as exc:
        return [f"ground contacts: none analysed: {exc}"]
    rule = (
        "declared" if robot.contacts is not None
        else f"collision shapes within {CONTACT_TOL * 1e3:g} mm of the wheels' ground plane, above or into it"
    )  # fmt: skip
    lines = [f"ground contacts ({rule}); ground at z = {geom.ground_z:.4f} m in the root frame:"]
    for name, point, height, how in zip(geom.names, geom.points, geom.heights, geom.sources):
        lines.append(f"  {name}: x {point[0]:+.4f} m, y {point[1]:+.4f} m, {height * 1e3:+.1f} mm above the ground "
                     f"({how})")  # fmt: skip
    lines += [f"warning: {w.message}" for w in caught if issubclass(w.category, MobmanWarning)]
    lines += [f"warning: {note}" for note in geom.notes]
    return lines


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
