"""A recorded 3-D animation of a motion, as one self-contained HTML page (meshcat).

The robot's URDF visuals (boxes, cylinders, spheres) are placed with
Pinocchio's forward kinematics at each animation frame, wheels turning at
their integrated angles. meshcat's server (a local subprocess, loopback
only) assembles the page with three.js inlined, so the file opens from disk
with no network; the server is always shut down before returning.
"""

from __future__ import annotations

import contextlib
import io
import subprocess
from collections.abc import Iterator
from pathlib import Path

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as mt
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from numpy.typing import NDArray

from mobman.errors import MobmanError
from mobman.robot import Robot

FRAME_RATE = 30  # animation frames per second
_CYLINDER_TO_MESHCAT = mt.rotation_matrix(np.pi / 2, [1.0, 0.0, 0.0])  # URDF z-axis cylinders, meshcat y-axis


@contextlib.contextmanager
def meshcat_server() -> Iterator[meshcat.Visualizer]:
    """A meshcat visualizer whose server subprocess is ended on exit, whatever happens."""
    with contextlib.redirect_stdout(io.StringIO()):
        vis = meshcat.Visualizer()
    proc: subprocess.Popen[bytes] | None = getattr(vis.window, "server_proc", None)
    try:
        yield vis
    finally:
        with contextlib.suppress(Exception):
            vis.window.zmq_socket.close(linger=0)
        if proc is not None and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


MESH_LOADERS = {".stl": mg.StlMeshGeometry, ".obj": mg.ObjMeshGeometry, ".dae": mg.DaeMeshGeometry}


def _shape(obj: pin.GeometryObject) -> tuple[mg.Geometry, bool]:
    """meshcat geometry of a geometry object (a coal primitive or a mesh file), and whether it is a z cylinder."""
    geometry = obj.geometry
    name = type(geometry).__name__
    path = Path(obj.meshPath) if obj.meshPath else None
    if path is not None and path.suffix.lower() in MESH_LOADERS and path.is_file():
        return MESH_LOADERS[path.suffix.lower()].from_file(str(path)), False
    if name == "Box":
        return mg.Box((2.0 * np.asarray(geometry.halfSide)).tolist()), False  # type: ignore[attr-defined]
    if name == "Cylinder":
        return mg.Cylinder(float(2.0 * geometry.halfLength), float(geometry.radius)), True  # type: ignore[attr-defined]
    if name == "Sphere":
        return mg.Sphere(float(geometry.radius)), False  # type: ignore[attr-defined]
    raise MobmanError(f"the viewer draws boxes, cylinders, spheres and STL/OBJ/DAE meshes; this robot has a {name}")


def _material(rgba: NDArray[np.float64]) -> mg.MeshPhongMaterial:
    r, g, b = (int(round(255 * float(c))) for c in rgba[:3])
    return mg.MeshPhongMaterial(color=(r << 16) + (g << 8) + b, opacity=float(rgba[3]), transparent=bool(rgba[3] < 1))


def _path_line(points: NDArray[np.float64], color: int) -> mg.Line:
    xyz = np.vstack([points[:, 0], points[:, 1], np.full(len(points), 0.002)]).astype(np.float32)
    return mg.Line(mg.PointsGeometry(xyz), mg.LineBasicMaterial(color=color, linewidth=2))


def animation_html(robot: Robot, t: NDArray[np.float64], q_full: NDArray[np.float64]) -> str:
    """The page animating ``robot.model`` through configurations ``q_full`` (N, nq) at times ``t`` [s].

    Frames are taken at FRAME_RATE by linear interpolation in the tangent
    space (pin.interpolate), so any sampling of the motion plays in real time.
    """
    model = robot.model
    if q_full.ndim != 2 or q_full.shape[1] != model.nq or len(t) != len(q_full):
        raise MobmanError(f"configurations must be ({len(t)}, {model.nq}), got {q_full.shape}")
    try:
        geom = pin.buildGeomFromUrdfString(
            model, robot.urdf, pin.GeometryType.VISUAL, package_dirs=list(robot.package_dirs)
        )
    except ValueError as exc:
        raise MobmanError(f"cannot build the robot's visuals: {exc}") from exc
    data, gdata = model.createData(), geom.createData()
    frame_times = np.arange(0.0, t[-1] - t[0] + 1e-12, 1.0 / FRAME_RATE) + t[0]
    shapes = [(g.name, *_shape(g), g.meshColor) for g in geom.geometryObjects]
    scales = [np.diag([*g.meshScale, 1.0]) for g in geom.geometryObjects]
    with meshcat_server() as vis:
        root = vis["robot"]
        for name, shape, _, rgba in shapes:
            root[name].set_object(shape, _material(rgba))
        paths = vis["paths"]
        pin.framesForwardKinematics(model, data, q_full[0])
        ee = model.getFrameId(robot.end_effector)
        traces: dict[str, list[NDArray[np.float64]]] = {"F": [], "E": []}
        anim = Animation(default_framerate=FRAME_RATE)
        for k, tk in enumerate(frame_times):
            i = int(np.clip(np.searchsorted(t, tk, side="right") - 1, 0, len(t) - 2))
            alpha = float(np.clip((tk - t[i]) / (t[i + 1] - t[i]), 0.0, 1.0))
            q = pin.interpolate(model, q_full[i], q_full[i + 1], alpha)
            pin.framesForwardKinematics(model, data, q)
            pin.updateGeometryPlacements(model, data, geom, gdata, q)
            traces["F"].append(q[:2].copy())
            traces["E"].append(data.oMf[ee].translation[:2].copy())
            with anim.at_frame(vis, k) as frame:
                for g, (name, _, is_cylinder, _), scale in zip(gdata.oMg, shapes, scales):
                    pose = g.homogeneous @ _CYLINDER_TO_MESHCAT if is_cylinder else g.homogeneous @ scale
                    frame["robot"][name].set_transform(pose)
        paths["F"].set_object(_path_line(np.array(traces["F"]), 0xE0A000))
        paths["end_effector"].set_object(_path_line(np.array(traces["E"]), 0xD01010))
        # Look at the middle of the motion from behind and above its start.
        centre = np.mean(np.array(traces["F"]), axis=0)
        vis["/Cameras/default"].set_transform(mt.translation_matrix([centre[0], centre[1], 0.3]))
        vis["/Cameras/default/rotated/<object>"].set_property("position", [-0.9, 1.3, -1.9])
        vis.set_animation(anim, play=True, repetitions=1000)
        return vis.static_html()


VIEW_COLUMNS = ("t", "x_F", "y_F", "phi", "theta_1", "theta_2")
"""Columns a result file needs for :func:`view_result`, beside the wheel angles or rates."""


def view_result(robot: Robot, columns: dict[str, NDArray[np.float64]], source: str = "result") -> str:
    """animation.html of a result file's columns (as :func:`mobman.results.read_csv` returns them).

    The wheel angles come from ``theta_l``/``theta_r``, or else from the
    trapezoidal integral of ``theta_l_dot``/``theta_r_dot``.
    """
    from scipy.integrate import cumulative_trapezoid

    from mobman.motion import check_times

    missing = [c for c in VIEW_COLUMNS if c not in columns]
    if missing:
        raise MobmanError(f"{source} lacks the column(s) {', '.join(missing)}")
    t = check_times(columns["t"])
    coords = ["x_F", "y_F", "phi", *(f"theta_{i + 1}" for i in range(len(robot.arm_joints)))]
    for name in coords:
        if name not in columns:
            raise MobmanError(f"{source} lacks the column {name}")
        bad = np.flatnonzero(~np.isfinite(columns[name]))
        if bad.size:
            raise MobmanError(f"{source}: {name} is not finite at t={t[bad[0]]} s")
    q = np.column_stack([columns[c] for c in coords])
    if "theta_l" in columns and "theta_r" in columns:
        wheel = np.column_stack([columns["theta_l"], columns["theta_r"]])
    elif "theta_l_dot" in columns and "theta_r_dot" in columns:
        rates = np.column_stack([columns["theta_l_dot"], columns["theta_r_dot"]])
        wheel = cumulative_trapezoid(rates, t, axis=0, initial=0.0)
    else:
        raise MobmanError(f"{source} has neither wheel angles (theta_l, theta_r) nor rates (theta_l_dot, theta_r_dot)")
    if not np.all(np.isfinite(wheel)):
        raise MobmanError(f"{source}: wheel angles or rates are not finite")
    zeros = np.zeros_like(q)
    q_full, _, _ = robot.full_state(q, zeros, zeros, wheel, np.zeros_like(wheel), np.zeros_like(wheel))
    return animation_html(robot, t, q_full)
