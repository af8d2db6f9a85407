"""A recorded 3-D animation of a motion, as one self-contained HTML page (meshcat's viewer, no server).

The robot's URDF visuals (boxes, cylinders, spheres, STL/OBJ/DAE meshes) are
placed with Pinocchio's forward kinematics at each animation frame, wheels
turning at their integrated angles; overlays (points and closed polylines,
for example a zero-moment point and a support polygon) move with them. A
visual's URDF colour wins; a DAE or OBJ mesh without one is drawn with the
colours its file carries (COLLADA effects, the OBJ's MTL library). The
camera frames the box swept by the whole robot over the motion. The page is
recorded in memory (:class:`mobman.report.scene.Recorder`): no server, no process,
no socket.
"""

from __future__ import annotations

import base64
import mimetypes
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import meshcat.geometry as mg
import meshcat.transformations as mt
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from mobman.errors import ViewerError
from mobman.report.scene import Keyframes, MeshFile, Recorder
from mobman.report.stl_meshes import StlMesh, without_stl_meshes
from mobman.report.visuals import drawable_urdf
from mobman.robot.robot import Robot

FRAME_RATE = 30  # animation frames per second
CAMERA_FOV = 75.0  # meshcat's vertical field of view [deg]; the page is assumed at least as wide as high
CAMERA_ELEVATION = 30.0  # the camera looks down at the swept box from this angle above the horizon [deg]
CAMERA_MARGIN = 1.1  # the box is framed with this much room
MARKER_RADIUS = 0.04  # an overlay point's sphere [m]
LINE_RADIUS = 0.006  # an overlay polyline's tubes [m]
_CYLINDER_TO_MESHCAT = mt.rotation_matrix(np.pi / 2, [1.0, 0.0, 0.0])  # URDF z-axis cylinders, meshcat y-axis
# Start the animation once the first frames (mesh upload, shader compilation) are drawn, so that it does not
# jump ahead by the loading time.
_RESTART = (
    "requestAnimationFrame(() => requestAnimationFrame(() => { viewer.animator.reset(); viewer.animator.play(); }));"
)
MESH_LOADERS = {".stl": mg.StlMeshGeometry, ".obj": mg.ObjMeshGeometry, ".dae": mg.DaeMeshGeometry}


@dataclass(frozen=True)
class Overlay:
    """World points drawn over the animation: a sphere marker (k = 1) or a closed polyline (k >= 2).

    Attributes:
        name: a label, unique among a page's overlays (no "/").
        color: RGB, each in [0, 1].
        points: (N, k, 3) world positions [m] at the motion's N sample times,
            interpolated linearly on the animation frames like the robot.
    """

    name: str
    color: tuple[float, float, float]
    points: NDArray[np.float64]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or "/" in self.name:
            raise ViewerError(f"an overlay's name must be a non-empty string without '/', got {self.name!r}")
        try:
            rgb = tuple(float(c) for c in self.color)
            points = np.array(self.points, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ViewerError(f"overlay {self.name!r}: colour and points must be numbers ({exc})") from exc
        if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb):
            raise ViewerError(f"overlay {self.name!r}: colour must be 3 values in [0, 1], got {self.color!r}")
        if points.ndim != 3 or points.shape[2] != 3 or points.shape[1] < 1:
            raise ViewerError(f"overlay {self.name!r}: points must be (N, k, 3) with k >= 1, got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise ViewerError(
                f"overlay {self.name!r}: points are not finite at sample {np.argwhere(~np.isfinite(points))[0][0]}"
            )
        object.__setattr__(self, "color", rgb)
        object.__setattr__(self, "points", points)


def _hex(rgb: ArrayLike) -> int:
    r, g, b = (int(round(255 * float(c))) for c in np.asarray(rgb)[:3])
    return (r << 16) + (g << 8) + b


def _material(rgba: NDArray[np.float64]) -> mg.MeshPhongMaterial:
    return mg.MeshPhongMaterial(color=_hex(rgba), opacity=float(rgba[3]), transparent=bool(rgba[3] < 1))


def _data_uris(folder: Path, names: Sequence[str]) -> dict[str, str] | None:
    """The files a mesh refers to (textures) as ``data:`` URIs, by name; None when one is missing."""
    out = {}
    for name in names:
        path = folder / name
        if not path.is_file():
            return None
        mime = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
        out[name] = f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")
    return out


def _own_colours(path: Path) -> MeshFile | None:
    """The mesh drawn with the colours its file carries, or None when it has none (or refers to a missing file)."""
    text = path.read_text(encoding="utf-8", errors="replace")
    if path.suffix.lower() == ".dae":
        if not re.search(r"<effect\b", text):
            return None
        images = re.search(r"<library_images>(.*?)</library_images>", text, re.S)
        names = re.findall(r"<init_from>\s*(.*?)\s*</init_from>", images.group(1)) if images else []
        resources = _data_uris(path.parent, names)
        return None if resources is None else MeshFile("dae", text, resources=resources)
    if path.suffix.lower() == ".obj":
        libraries = [n for line in text.splitlines() if line.startswith("mtllib ") for n in line.split()[1:]]
        if not libraries or not all((path.parent / n).is_file() for n in libraries):
            return None
        mtl = "\n".join((path.parent / n).read_text(encoding="utf-8", errors="replace") for n in libraries)
        maps = [line.split()[-1] for line in mtl.splitlines() if line.strip().lower().startswith(("map_", "bump"))]
        resources = _data_uris(path.parent, maps)
        return None if resources is None else MeshFile("obj", text, mtl=mtl, resources=resources)
    return None


def _visual(obj: pin.GeometryObject, stl: StlMesh | None = None) -> tuple[Any, mg.Material | None, NDArray[np.float64]]:
    """A geometry object's meshcat object (or geometry and material) and its placement in the geometry's frame.

    The placement carries a mesh's URDF scale (an animation moves and turns,
    it does not scale) and turns meshcat's y-axis cylinders onto URDF's z axis. ``stl``: the STL mesh
    that Pinocchio was not given for this object (:mod:`mobman.report.stl_meshes`).
    """
    if stl is not None:  # an STL file carries no colours of its own
        return mg.StlMeshGeometry.from_file(str(stl.path)), _material(obj.meshColor), np.diag([*stl.scale, 1.0])
    geometry = obj.geometry
    kind = type(geometry).__name__
    path = Path(obj.meshPath) if obj.meshPath else None
    if path is not None and path.suffix.lower() in MESH_LOADERS and path.is_file():
        scale = np.diag([*obj.meshScale, 1.0])
        own = None if obj.overrideMaterial else _own_colours(path)
        if own is not None:
            return own, None, scale
        return MESH_LOADERS[path.suffix.lower()].from_file(str(path)), _material(obj.meshColor), scale
    material = _material(obj.meshColor)
    if kind == "Box":
        return mg.Box((2.0 * np.asarray(geometry.halfSide)).tolist()), material, np.eye(4)  # type: ignore[attr-defined]
    if kind == "Cylinder":
        cylinder = mg.Cylinder(float(2.0 * geometry.halfLength), float(geometry.radius))  # type: ignore[attr-defined]
        return cylinder, material, _CYLINDER_TO_MESHCAT
    if kind == "Sphere":
        return mg.Sphere(float(geometry.radius)), material, np.eye(4)  # type: ignore[attr-defined]
    raise ViewerError(f"the viewer draws boxes, cylinders, spheres and STL/OBJ/DAE meshes; this robot has a {kind}")


def _path_line(points: NDArray[np.float64], color: int) -> mg.Line:
    xyz = np.vstack([points[:, 0], points[:, 1], np.full(len(points), 0.002)]).astype(np.float32)
    return mg.Line(mg.PointsGeometry(xyz), mg.LineBasicMaterial(color=color, linewidth=2))


def _local_boxes(geom: pin.GeometryModel, stl: dict[str, StlMesh]) -> NDArray[np.float64]:
    """The 8 corners of each geometry's bounding box in its own frame, (G, 8, 3) [m] (an STL mesh's from ``stl``)."""
    corners = []
    for obj in geom.geometryObjects:
        if obj.name in stl:
            lo, hi = stl[obj.name].lo, stl[obj.name].hi
        else:
            obj.geometry.computeLocalAABB()
            lo, hi = np.asarray(obj.geometry.aabb_local.min_), np.asarray(obj.geometry.aabb_local.max_)
        corners.append([[(lo, hi)[i >> b & 1][b] for b in range(3)] for i in range(8)])
    return np.array(corners, dtype=float).reshape(len(corners), 8, 3)


def _camera(
    lo: NDArray[np.float64], hi: NDArray[np.float64], heading: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Camera target and position [m, world] that keep the box [lo, hi] in view.

    The camera looks across ``heading`` (a horizontal direction, the way the
    motion goes: it reads left to right), down at CAMERA_ELEVATION, from the
    nearest distance at which every corner of the box lies inside the view
    (vertical field CAMERA_FOV, the horizontal one taken as wide).
    """
    target = 0.5 * (lo + hi)
    right = np.array([heading[0], heading[1], 0.0]) / np.hypot(heading[0], heading[1])
    elevation = np.radians(CAMERA_ELEVATION)
    level = np.cross([0.0, 0.0, 1.0], right)  # the horizontal viewing direction
    back = -np.cos(elevation) * level + np.sin(elevation) * np.array([0.0, 0.0, 1.0])  # target -> camera
    up = np.cross(back, right)
    corners = np.array([[(lo, hi)[i >> b & 1][b] for b in range(3)] for i in range(8)]) - target
    half = np.tan(np.radians(CAMERA_FOV) / 2)
    toward = corners @ back  # how much nearer to the camera than the target each corner is
    needed = toward + np.maximum(np.abs(corners @ right), np.abs(corners @ up)) / half
    distance = max(CAMERA_MARGIN * float(np.max(needed)), 0.5)
    return target, target + distance * back


def _to_camera_frame(p: NDArray[np.float64]) -> list[float]:
    """World (z up) to meshcat's camera frame /Cameras/default/rotated (y up)."""
    return [float(p[0]), float(p[2]), float(-p[1])]


def _segment(a: NDArray[np.float64], b: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    """Placement of a unit meshcat cylinder (axis y) on the segment a-b, and the segment's length [m]."""
    axis = b - a
    length = float(np.linalg.norm(axis))
    pose = np.eye(4)
    if length > 1e-9:
        pose[:3, :3] = pin.Quaternion.FromTwoVectors(np.array([0.0, 1.0, 0.0]), axis / length).matrix()
    pose[:3, 3] = 0.5 * (a + b)
    return pose, max(length, 1e-6)


def _draw_overlays(rec: Recorder, overlays: Sequence[Overlay]) -> None:
    for o in overlays:
        material = mg.MeshPhongMaterial(color=_hex(o.color))
        node = rec["overlays"][o.name]
        if o.points.shape[1] == 1:
            node.set_object(mg.Sphere(MARKER_RADIUS), material)
        for j in range(_segments(o)):
            node[str(j)].set_object(mg.Cylinder(1.0, LINE_RADIUS), material)


def _segments(o: Overlay) -> int:
    k = o.points.shape[1]
    return 0 if k == 1 else 1 if k == 2 else k


def _overlay_tracks(anim: Keyframes, node: Recorder, o: Overlay, lower: NDArray[np.intp],
                   alphas: NDArray[np.float64]) -> None:  # fmt: skip
    """An overlay's keyframes at its points interpolated on the animation frames: a marker's placement, or
    each segment's placement and length (a unit cylinder along y, scaled)."""
    a = alphas[:, None, None]
    points = (1.0 - a) * o.points[lower] + a * o.points[lower + 1]  # (frames, k, 3) [m]
    if points.shape[1] == 1:
        placement = np.broadcast_to(np.eye(4), (len(points), 4, 4)).copy()
        placement[:, :3, 3] = points[:, 0]
        anim.transforms(node, placement)
    k = points.shape[1]
    for j in range(_segments(o)):
        poses, lengths = zip(*(_segment(p[j], p[(j + 1) % k]) for p in points))
        anim.transforms(node[str(j)], np.array(poses))
        anim.track(node[str(j)], "scale", "vector3", [[1.0, length, 1.0] for length in lengths])


def _visuals(robot: Robot, urdf: str) -> tuple[pin.GeometryModel, dict[str, StlMesh]]:
    """The robot's visual geometry placed by Pinocchio, its STL meshes read here (by visual name)."""
    light, stl = without_stl_meshes(urdf)
    dirs = list(robot.package_dirs)
    try:
        geom = pin.buildGeomFromUrdfString(robot.model, light, pin.GeometryType.VISUAL, package_dirs=dirs)
        if not stl.keys() <= {g.name for g in geom.geometryObjects}:  # named otherwise: Pinocchio reads them all
            geom, stl = pin.buildGeomFromUrdfString(robot.model, urdf, pin.GeometryType.VISUAL, package_dirs=dirs), {}
    except ValueError as exc:
        raise ViewerError(f"cannot build the robot's visuals: {exc}") from exc
    return geom, stl


def animation_html(
    robot: Robot, t: NDArray[np.float64], q_full: NDArray[np.float64], *, overlays: Sequence[Overlay] = ()
) -> str:
    """The page animating ``robot.model`` through configurations ``q_full`` (N, nq) at times ``t`` [s].

    Frames are taken at FRAME_RATE by linear interpolation in the tangent
    space (pin.interpolate), so any sampling of the motion plays in real
    time; ``overlays`` (points given at the same N times) are interpolated
    linearly on the same frames.
    """
    model = robot.model
    t = np.asarray(t, dtype=float)
    q_full = np.asarray(q_full, dtype=float)
    if q_full.ndim != 2 or q_full.shape[1] != model.nq or len(t) != len(q_full) or len(t) < 2:
        raise ViewerError(f"configurations must be ({len(t)}, {model.nq}) with at least 2 samples, got {q_full.shape}")
    names = [o.name for o in overlays]
    for o in overlays:
        if len(o.points) != len(t):
            raise ViewerError(f"overlay {o.name!r} has {len(o.points)} samples, the motion {len(t)}")
        if names.count(o.name) > 1:
            raise ViewerError(f"two overlays are named {o.name!r}")
    source = Path(robot.source)
    urdf = drawable_urdf(robot.urdf, tuple(robot.package_dirs), source.parent if source.is_file() else None)
    geom, stl = _visuals(robot, urdf)
    data, gdata = model.createData(), geom.createData()
    frame_times = np.arange(0.0, t[-1] - t[0] + 1e-12, 1.0 / FRAME_RATE) + t[0]
    lower = np.clip(np.searchsorted(t, frame_times, side="right") - 1, 0, len(t) - 2)
    alphas = np.clip((frame_times - t[lower]) / (t[lower + 1] - t[lower]), 0.0, 1.0)
    visuals = [(g.name, *_visual(g, stl.get(g.name))) for g in geom.geometryObjects]
    rec = Recorder()
    for name, shape, material, local in visuals:  # the animation moves robot/<name>; its shape sits below
        rec["robot"][name]["shape"].set_object(shape, material)
        rec["robot"][name]["shape"].set_transform(local)
    _draw_overlays(rec, overlays)
    ee = model.getFrameId(robot.end_effector)
    traces: dict[str, list[NDArray[np.float64]]] = {"F": [], "E": []}
    placements = np.empty((len(frame_times), len(visuals), 4, 4))
    for k, (i, alpha) in enumerate(zip(lower, alphas)):
        q = pin.interpolate(model, q_full[i], q_full[i + 1], float(alpha))
        pin.framesForwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, geom, gdata, q)
        traces["F"].append(q[:2].copy())
        traces["E"].append(data.oMf[ee].translation[:2].copy())
        placements[k] = np.reshape([g.homogeneous for g in gdata.oMg], (-1, 4, 4))  # (0, 4, 4) without visuals
    anim = Keyframes(FRAME_RATE)  # every path keyed at every frame, in the order meshcat's Animation keeps
    for j, (name, *_) in enumerate(visuals):
        anim.transforms(rec["robot"][name], placements[:, j])
    for o in overlays:
        _overlay_tracks(anim, rec["overlays"][o.name], o, lower, alphas)
    rec["paths"]["F"].set_object(_path_line(np.array(traces["F"]), 0xE0A000))
    rec["paths"]["end_effector"].set_object(_path_line(np.array(traces["E"]), 0xD01010))
    corners = _local_boxes(geom, stl)
    swept = np.einsum("kgij,gcj->kgci", placements[..., :3, :3], corners) + placements[:, :, None, :3, 3]
    swept = np.concatenate([swept.reshape(-1, 3), *(o.points.reshape(-1, 3) for o in overlays)])
    if not swept.size:  # a robot without visuals: frame the path of F (and its end effector)
        path = np.vstack([np.array(traces["F"]), np.array(traces["E"])])
        swept = np.column_stack([path, np.zeros(len(path))])
    travel = traces["F"][-1] - traces["F"][0]  # the camera looks across it, or across the start heading
    heading = travel if np.hypot(*travel) > 1e-3 else np.array([np.cos(q_full[0, 2]), np.sin(q_full[0, 2])])
    target, eye = _camera(swept.min(axis=0), swept.max(axis=0), heading)
    camera = rec["/Cameras/default/rotated/<object>"]
    camera.set_property("position", _to_camera_frame(eye))
    camera.set_property("far", max(100.0, 4.0 * float(np.linalg.norm(eye - target))))  # [m]
    rec.set_animation(anim, play=True, repetitions=1000)
    x, y, z = _to_camera_frame(target)
    return rec.static_html(
        title=f"mobman: {robot.name}",
        script=f"viewer.controls.target.set({x!r}, {y!r}, {z!r});\nviewer.controls.update();\n{_RESTART}",
    )
