"""A platform motion from ROS: a geometry_msgs/TwistStamped timeline or a nav_msgs/Path with stamps.

- Twist timeline (:class:`TwistPlatform`): the axle midpoint's forward speed
  u = linear.x [m/s] and the turn rate w = angular.z [rad/s] at each stamp,
  each joined by a not-a-knot cubic spline (C^2: accelerations continuous;
  a diff_drive_controller holds each command until the next, whose steps
  would make the accelerations infinite), then integrated as a unicycle:
  phi = phi_0 + integral of w (the spline's exact antiderivative), x and y
  of the axle midpoint by DOP853 quadrature; F lies l_G ahead,
  v_F = u e(phi) + l_G w n(phi) (Eq. (1)). Feasible by construction. On a base that is not a differential
  drive (mecanum, steered, caster; F the root link's origin, l_G = 0), linear.y = v adds v n(phi) to v_F.
- Path (:class:`PosePath`): the poses of the root link at their stamps; F's
  pose from each, and x_F, y_F and the unwrapped heading each joined by a
  not-a-knot cubic spline. Nothing makes a path respect the no-slip
  constraint; the summary reports its residual.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import ScenarioError, TrajectoryError, shown
from mobman.motion import check_times
from mobman.trajectories import PlatformMotion

Arr = NDArray[np.float64]
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
PATH = "nav_msgs/msg/Path"


def _yaw(q: dict[str, Any]) -> float:
    return math.atan2(2.0 * (q["w"] * q["z"] + q["x"] * q["y"]), 1.0 - 2.0 * (q["y"] ** 2 + q["z"] ** 2))


def _stamp(header: Any, where: str) -> float:
    try:
        return float(header["stamp"]["sec"]) + 1e-9 * float(header["stamp"]["nanosec"])
    except (KeyError, TypeError, ValueError):
        raise ScenarioError(f"{where}: no header.stamp with sec and nanosec") from None


def _spline_times(t: ArrayLike, source: str, items: str, kind: str) -> Arr:
    """Stamps [s] that a not-a-knot cubic spline can join: increasing, at least 4 of them."""
    try:
        tt = check_times(t)
    except TrajectoryError as exc:
        raise TrajectoryError(f"{source}: {exc}") from None
    if len(tt) < 4:
        raise TrajectoryError(f"{source}: {len(tt)} {items}; a {kind} needs at least 4")
    return tt


class TwistPlatform(PlatformMotion):
    """u(t), w(t) through samples, integrated from ``pose0`` = (x_F, y_F, phi) at the first time (module docstring)."""

    def __init__(self, t: ArrayLike, u: ArrayLike, w: ArrayLike, l_G: float,
                 pose0: tuple[float, float, float] = (0.0, 0.0, 0.0), source: str = "twist",
                 v: ArrayLike | None = None) -> None:  # fmt: skip
        from scipy.interpolate import CubicSpline

        from mobman.trajectories.platform import _integrate

        tt = _spline_times(t, source, "twists", "timeline")
        self.span = (float(tt[0]), float(tt[-1]))
        self.u, self.w = CubicSpline(tt, np.asarray(u, dtype=float)), CubicSpline(tt, np.asarray(w, dtype=float))
        self.v = None if v is None else CubicSpline(tt, np.asarray(v, dtype=float))  # sideways: holonomic bases
        x0, y0, phi0 = (float(v) for v in pose0)
        self.heading = self.w.antiderivative()
        self.phi0 = phi0 - float(self.heading(tt[0]))
        self.l_G = float(l_G)
        # the axle midpoint G starts l_G behind F
        gx0, gy0 = x0 - self.l_G * math.cos(phi0), y0 - self.l_G * math.sin(phi0)

        def rate(time: float, xy: Arr) -> Arr:
            phi = self.phi0 + float(self.heading(time))
            speed, side = float(self.u(time)), 0.0 if self.v is None else float(self.v(time))
            c, s = math.cos(phi), math.sin(phi)
            return np.array([speed * c - side * s, speed * s + side * c])

        self._g = _integrate(rate, self.span, [gx0, gy0], f"{source}: the unicycle")

    def at(self, t: ArrayLike) -> tuple[Arr, Arr, Arr]:
        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), *self.span)
        phi = self.phi0 + self.heading(tt)
        u, w, ud, wd = self.u(tt), self.w(tt), self.u(tt, 1), self.w(tt, 1)
        c, s, lg = np.cos(phi), np.sin(phi), self.l_G
        gx, gy = self._g(tt)
        x, y = gx + lg * c, gy + lg * s
        xd, yd = u * c - lg * w * s, u * s + lg * w * c
        xdd = ud * c - u * w * s - lg * (wd * s + w * w * c)
        ydd = ud * s + u * w * c + lg * (wd * c - w * w * s)
        if self.v is not None:  # body-frame sideways speed v: + v (-sin phi, cos phi) and its derivative
            v, vd = self.v(tt), self.v(tt, 1)
            xd, yd = xd - v * s, yd + v * c
            xdd, ydd = xdd - vd * s - v * w * c, ydd + vd * c - v * w * s
        return np.stack([x, y, phi], -1), np.stack([xd, yd, w], -1), np.stack([xdd, ydd, wd], -1)


class PosePath(PlatformMotion):
    """F's pose through stamped poses: x_F, y_F and the unwrapped phi, each a not-a-knot cubic spline."""

    def __init__(self, t: ArrayLike, pose: ArrayLike, source: str = "path") -> None:
        from scipy.interpolate import CubicSpline

        tt = _spline_times(t, source, "poses", "path")
        p = np.asarray(pose, dtype=float).copy()
        p[:, 2] = np.unwrap(p[:, 2])
        self.span = (float(tt[0]), float(tt[-1]))
        self.spline = CubicSpline(tt, p, axis=0)

    def at(self, t: ArrayLike) -> tuple[Arr, Arr, Arr]:
        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), *self.span)
        return self.spline(tt), self.spline(tt, 1), self.spline(tt, 2)


def read_twists(path: Path, topic: str | None, robot: Any, pose0: tuple[float, float, float]) -> TwistPlatform:
    """A TwistStamped timeline (YAML or bag) as :class:`TwistPlatform`, times from the first stamp."""
    from mobman.ros.trajectory import read_documents

    where = shown(str(path))
    docs, _ = read_documents(path, TWIST_STAMPED, topic, "platform")
    rows = []
    for i, doc in enumerate(docs):
        here = f"{where}, message {i}"
        if not isinstance(doc, dict) or "twist" not in doc or "header" not in doc:
            raise ScenarioError(f"{here}: not a {TWIST_STAMPED} (header and twist)")
        tw = doc["twist"]
        try:
            rows.append((_stamp(doc["header"], here), float(tw["linear"]["x"]), float(tw["angular"]["z"]),
                         float(tw["linear"]["y"])))  # fmt: skip
        except (KeyError, TypeError, ValueError):
            raise ScenarioError(f"{here}: twist needs linear.x, linear.y and angular.z") from None
    arr = np.array(rows, dtype=float).reshape(-1, 4)
    sideways = np.flatnonzero(np.abs(arr[:, 3]) > 0)
    skid = getattr(robot, "skid", None) is not None
    free = not getattr(robot, "is_differential", True) and not skid
    if skid:  # F lies l_G ahead of the ICR point, which cannot move sideways: F's sideways speed is l_G w
        implied = float(robot.reference_offset) * arr[:, 2]
        off = np.flatnonzero(np.abs(arr[:, 3] - implied) > 1e-9 + 1e-6 * np.abs(implied))
        if off.size:
            i = int(off[0])
            raise ScenarioError(f"{where}, message {i}: linear.y = {arr[i, 3]:g} m/s: a skid-steered base's F moves "
                                f"sideways only with its turn, l_G angular.z = {implied[i]:g} m/s (the ICR model)")
    elif sideways.size and not free:
        i = int(sideways[0])
        raise ScenarioError(f"{where}, message {i}: linear.y = {arr[i, 3]:g} m/s: a differential drive cannot move "
                            "sideways")  # fmt: skip
    t = arr[:, 0] - (arr[0, 0] if len(arr) else 0.0)
    side = arr[:, 3] if free and sideways.size else None
    return TwistPlatform(t, arr[:, 1], arr[:, 2], robot.reference_offset, pose0, f"twists {path}", side)


def read_path(path: Path, topic: str | None, robot: Any) -> PosePath:
    """A nav_msgs/Path (YAML or bag; its first message) of the root link as :class:`PosePath`, times from the first
    pose's stamp. Poses without distinct stamps (a planner's geometric path) are refused: they have no timing."""
    from mobman.ros.trajectory import _base_offset, read_documents

    where = shown(str(path))
    docs, _ = read_documents(path, PATH, topic, "platform")
    if not docs or not isinstance(docs[0], dict) or "poses" not in docs[0]:
        raise ScenarioError(f"{where}: not a {PATH} (no poses)")
    rows = []
    for i, item in enumerate(docs[0]["poses"]):
        here = f"{where}, pose {i}"
        try:
            p, o = item["pose"]["position"], item["pose"]["orientation"]
            rows.append((_stamp(item["header"], here), float(p["x"]), float(p["y"]), _yaw(o)))
        except (KeyError, TypeError, ValueError):
            raise ScenarioError(f"{here}: needs header.stamp, pose.position and pose.orientation") from None
    arr = np.array(rows, dtype=float).reshape(-1, 4)
    if len(arr) >= 2 and np.all(arr[:, 0] == arr[0, 0]):
        raise ScenarioError(f"{where}: every pose has the stamp {arr[0, 0]:g} s: a path without times cannot be a "
                            "motion (give a TwistStamped timeline, or stamp the poses)")  # fmt: skip
    dx, dy, dyaw = _base_offset(robot)
    phi = np.unwrap(arr[:, 3]) - dyaw
    xf = arr[:, 1] - np.cos(phi) * dx + np.sin(phi) * dy
    yf = arr[:, 2] - np.sin(phi) * dx - np.cos(phi) * dy
    return PosePath(arr[:, 0] - arr[0, 0], np.stack([xf, yf, phi], -1), f"path {path}")
