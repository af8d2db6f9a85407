"""Scenario files (TOML): a robot, a time grid, a platform motion and each joint's motion.

```toml
robot = "tiago_no_hand"          # "paper", a name of example-robot-data, or a URDF path
[time]
duration = 4.0                   # [s]
dt = 0.02                        # [s]
[platform]
type = "unicycle"                # "polynomial" | "unicycle" | "path" | "waypoints"
speed = [0.0, 0.3]               # unicycle: forward speed coefficients in t [m/s, m/s^2, ...]
turn_rate = [0.2]                # unicycle: turn-rate coefficients [rad/s, ...]
[joints.arm_1_joint]
type = "soft_motion"             # "soft_motion" | "poly7" | "poly5" | "poly3" | "hold" | "csv"
start = 0.0
goal = 0.5
jmax = 2.0
amax = 1.0
vmax = 0.5
[check]
slip_tolerance = 1e-9            # [m/s]
[limits.arm_1_joint]             # optional: give or override an actuator's limits (wheels too), SI units
effort = 40.0                    # [N m, or N for a prismatic joint]
velocity = 1.5                   # [rad/s or m/s]
lower = -1.0                     # [rad or m]
upper = 2.5                      # [rad or m]
[outputs]
figures = true                   # PNG figures
svg = false                      # the figures as SVG too (as --svg; drawing them costs as much again)
animation = true                 # animation.html
[payload]                        # optional: a rigid body carried by a link (mobman.robot.payload)
mass = 2.0                       # [kg]
link = "arm_tool_link"           # default: the robot's end-effector frame
com = [0.0, 0.0, 0.05]           # centre of mass in that link's frame [m]
inertia = [1e-3, 1e-3, 1e-3]     # about the com [kg m^2]: ixx, iyy, izz or ixx, ixy, ixz, iyy, iyz, izz
```

A unicycle may give ``heading`` coefficients instead of ``turn_rate``. A skid-steered base (``base =
"skid_steer"``) takes the differential platforms and a ``[skid_steer]`` table (``rolling_resistance``,
``lateral_friction``, ``x_icr``: :mod:`mobman.robot.skid_friction`, docs/bases.md).

Polynomial platforms give x, y, phi coefficients; "path" gives x, y and
``phi0`` (heading integrated from Eq. (1)); "waypoints" gives ``points`` =
[[t, x, y], ...] of F (a clamped cubic spline, at rest at both ends) and
``phi0``. Polynomial joints give
``start``/``goal`` lists of boundary values and optionally ``t0``/``tf``.
"csv" joints read ``file`` (relative to the scenario), ``column`` (default: the joint's
name), ``time_column`` (default ``t``) and ``smoothing`` (see
:mod:`mobman.trajectories.sampled`). Joints not listed hold 0. ``[limits]`` gives any of
``effort``, ``velocity``, ``lower``, ``upper`` per actuator (:meth:`mobman.robot.Robot.with_limits`);
the scenario's robot carries them, so every check of its motion uses them. Values are data: nothing is
evaluated. Every error names the key and the value, and a misspelt key gets
a suggestion.
"""

from __future__ import annotations

import difflib
import stat
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.analysis.contact import ContactGeometry
from mobman.analysis.contact.analysis import DEFAULT_MU, check_sliding_friction, parse_ground
from mobman.analysis.verdicts import CutOff, Verdict, analyse
from mobman.dynamics.inverse import TorqueResult
from mobman.errors import MobmanError, ScenarioError, SingularKinematicsError, TrajectoryError, shown
from mobman.files.results import MAX_MAGNITUDE, layout, read_csv
from mobman.memory import check_motion
from mobman.motion import MAX_SAMPLES, Hold, JointMotions, JointTrajectory, Motion, sample_motion, time_grid
from mobman.numbers import finite_number
from mobman.robot.payload import Payload, attach_payload
from mobman.robot.pinocchio_model import LIMIT_NAMES, GivenLimits
from mobman.robot.robot import Robot, load_robot, near_axle_note
from mobman.tolerances import CUT_OFF_TOL, SLIP_TOLERANCE
from mobman.trajectories import (
    AxisPlatform,
    AxisPolynomial,
    HeadingAlongPath,
    HeadingFromConstraint,
    PlatformMotion,
    PolynomialPlatform,
    PoseWaypoints,
    Unicycle,
    WaypointPath,
    poly3,
    poly5,
    poly7,
    soft_motion,
)
from mobman.trajectories.sampled import SampledJoint

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


TOP_KEYS = {"robot", "wheels", "reference_offset", "wheel_radius", "track", "passive", "end_effector", "time",
            "platform", "joints", "check", "outputs", "payload", "ground", "limits",
            "couplings", "joint_friction", "base", "roller_angles", "skid_steer", "redundancy"}  # fmt: skip
COUPLING_KEYS = {"leader", "multiplier", "offset"}
ROS_PLATFORMS = ("twist", "ros_path")
"""Platform types read from ROS files (:data:`mobman.ros.scenario.PLATFORM_KEYS`, which a test holds equal)."""
PAYLOAD_KEYS = {"mass", "link", "com", "inertia"}
OUTPUT_KEYS = {"figures", "animation", "svg"}
_OUTPUT_DEFAULTS = {"figures": True, "animation": True, "svg": False}
TIME_KEYS = {"duration", "dt"}
PLATFORM_KEYS = {
    "polynomial": {"type", "x", "y", "phi"},
    "unicycle": {"type", "speed", "turn_rate", "heading", "start"},
    "path": {"type", "x", "y", "phi0"},
    "waypoints": {"type", "points", "phi0"},
    "holonomic": {"type", "x", "y", "phi", "points"},
}
DIFFERENTIAL_PLATFORMS = ("unicycle", "path", "waypoints")
"""Platform types whose heading follows a differential drive's Eq. (1) (they need its l_G)."""
JOINT_KEYS = {
    "soft_motion": {"type", "start", "goal", "jmax", "amax", "vmax", "v0", "a0", "vf", "af"},
    "poly7": {"type", "start", "goal", "t0", "tf"},
    "poly5": {"type", "start", "goal", "t0", "tf"},
    "poly3": {"type", "start", "goal", "t0", "tf"},
    "hold": {"type", "value"},
    "csv": {"type", "file", "column", "time_column", "smoothing"},
}
CHECK_KEYS = {"slip_tolerance"}
LIMIT_KEYS = set(LIMIT_NAMES)
MAX_SCENARIO_BYTES = 16 * 1024**2


def _hint(value: object, choices: Iterable[str], otherwise: str = "") -> str:
    """ "; did you mean 'x'?" for the closest of ``choices``, else ``otherwise``."""
    close = difflib.get_close_matches(str(value), sorted(choices), n=1)
    return f"; did you mean {close[0]!r}?" if close else otherwise


def _check_keys(table: dict[str, Any], allowed: set[str], where: str) -> None:
    for key in table:
        if key not in allowed:
            hint = _hint(key, allowed, f"; expected one of {', '.join(sorted(allowed))}")
            raise ScenarioError(f"unknown key {where}{shown(key)}{hint}")


def _table(value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ScenarioError(f"{where} must be a table, got {type(value).__name__} {shown(value)}")
    return value


def _number(value: Any, where: str, positive: bool = False) -> float:
    return finite_number(value, where, positive=positive, magnitude=MAX_MAGNITUDE, error=ScenarioError)


def _numbers(value: Any, where: str) -> list[float]:
    if not isinstance(value, list) or not value:
        raise ScenarioError(f"{where} must be a non-empty list of numbers, got {shown(value)}")
    return [_number(v, f"{where}[{i}]") for i, v in enumerate(value)]


@dataclass(frozen=True)
class Outputs:
    """What a scenario asks to be drawn beside its result files: figures (PNG; SVG too with ``svg``), the
    animation."""

    figures: bool = True
    animation: bool = True
    svg: bool = False


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario: the robot (with its ``[limits]``), the time grid, the platform and the joints' trajectories.

    ``warnings``: what the scenario's motion does not do as written (the ``cut_off`` profiles among them).
    """

    robot: Robot
    t: NDArray[np.float64]
    platform: PlatformMotion
    joints: tuple[JointTrajectory, ...]
    slip_tolerance: float
    source: str
    figures: bool = True
    animation: bool = True
    payload: Payload | None = None
    warnings: tuple[str, ...] = ()
    mu: float = DEFAULT_MU
    held: tuple[tuple[str, float], ...] = ()
    """The actuators the scenario does not name, with the value each holds (0 clamped into its limits)."""
    sampled_check: bool = True
    """Run :func:`mobman.motion.check_consistency` on the samples; False where every trajectory is a piecewise
    polynomial differentiated exactly (a JointTrajectory's points, a recorded run's splines), whose jerk may
    vary inside a segment more than the samples can resolve."""
    cut_off: tuple[CutOff, ...] = ()
    svg: bool = False
    """Write the figures as SVG too (``[outputs] svg``, or ``--svg``)."""

    @property
    def outputs(self) -> Outputs:
        return Outputs(self.figures, self.animation, self.svg)

    def verdict(
        self, result: TorqueResult, warnings: Sequence[str] = (), geometry: ContactGeometry | None = None
    ) -> Verdict:
        """:func:`mobman.analysis.verdicts.analyse` of ``result`` (a motion of this scenario) with the scenario's slip
        tolerance, ground friction, cut-off profiles and warnings, then ``warnings`` (the library's)."""
        return analyse(result, slip_tolerance=self.slip_tolerance, mu=self.mu, cut_off=self.cut_off,
                       warnings=(*self.warnings, *warnings), geometry=geometry)  # fmt: skip

    @property
    def joint_motions(self) -> JointMotions:
        """The arm joints' trajectories, in the robot's joint order."""
        return JointMotions(self.joints)

    def motion(self, t: ArrayLike | None = None, *, check: bool = True) -> Motion:
        """The motion sampled on the scenario's time grid (or at times ``t`` [s]).

        ``check``: run :func:`mobman.motion.check_consistency` (meaningful on a grid fine enough
        for the motion, such as the scenario's own).
        """
        names = layout(self.robot).coordinates
        check = check and self.sampled_check
        return sample_motion(self.platform, self.joint_motions, self.t if t is None else t, names, check=check)


def _platform(spec: dict[str, Any], robot: Robot, duration: float) -> PlatformMotion:
    kind = spec.get("type")
    if kind in ROS_PLATFORMS:
        raise ScenarioError(
            f"platform.type {kind!r} reads a ROS file, which mobman.ros.scenario.load_any_scenario does (mobman "
            "torques and retime); a sweep's cases and load_scenario take the platforms written in the scenario"
        )
    if kind not in PLATFORM_KEYS:
        hint = _hint(kind, PLATFORM_KEYS)
        raise ScenarioError(f"platform.type must be one of {', '.join(sorted(PLATFORM_KEYS))}, got {kind!r}{hint}")
    _check_keys(spec, PLATFORM_KEYS[kind], "platform.")
    if kind in DIFFERENTIAL_PLATFORMS and not (robot.is_differential or robot.skid is not None):
        raise ScenarioError(
            f"platform.type {kind!r} integrates a differential drive's heading (Eq. (1)); {robot.name} stands on a "
            f'{robot.base_kind} base: use "holonomic" (x, y, phi each its own motion) or "polynomial"'
        )
    if kind == "holonomic":
        return _holonomic(spec, duration)
    span = (0.0, duration)
    if kind == "polynomial":
        return PolynomialPlatform(*(_numbers(spec.get(k, [0.0]), f"platform.{k}") for k in ("x", "y", "phi")))
    if kind == "unicycle":
        start = _numbers(spec.get("start", [0.0, 0.0, 0.0]), "platform.start")
        if len(start) != 3:
            raise ScenarioError(f"platform.start must be [x, y, phi], got {start}")
        speed = _numbers(spec.get("speed", [0.0]), "platform.speed")
        if "heading" in spec:
            if "turn_rate" in spec:
                raise ScenarioError("platform: give either heading or turn_rate, not both")
            heading = np.polynomial.Polynomial(_numbers(spec["heading"], "platform.heading"))
            turn = [float(c) for c in heading.deriv(1).coef] if len(heading.coef) > 1 else [0.0]
            start[2] = float(heading(0.0))
        else:
            turn = _numbers(spec.get("turn_rate", [0.0]), "platform.turn_rate")
        return Unicycle(speed, turn, robot.reference_offset, span, (start[0], start[1], start[2]))
    phi0 = _number(spec.get("phi0", 0.0), "platform.phi0")
    if kind == "waypoints":
        path = _points(spec, "[t, x, y]", duration, WaypointPath)
        return HeadingAlongPath(path, robot.reference_offset, span, phi0)
    x, y = _numbers(spec.get("x", [0.0]), "platform.x"), _numbers(spec.get("y", [0.0]), "platform.y")
    return HeadingFromConstraint(x, y, robot.reference_offset, span, phi0)


def _points(spec: dict[str, Any], row: str, duration: float, build: Any) -> Any:
    """``build`` (a waypoint platform class) of ``platform.points``: at least two rows like ``row``
    ("[t, x, y]"), spanning [0, duration] [s]."""
    points = spec.get("points")
    if not isinstance(points, list) or len(points) < 2:
        raise ScenarioError(f"platform.points must be a list of at least two {row}, got {points!r}")
    rows = [_numbers(p, f"platform.points[{i}]") for i, p in enumerate(points)]
    if any(len(p) != row.count(",") + 1 for p in rows):
        raise ScenarioError(f"each of platform.points must be {row}")
    motion = build(rows)
    if motion.t0 > 0.0 or motion.tf < duration:
        raise ScenarioError(f"platform.points span [{motion.t0}, {motion.tf}] s, not the scenario's [0, {duration}] s")
    return motion


def _holonomic(spec: dict[str, Any], duration: float) -> PlatformMotion:
    """``type = "holonomic"``: x, y, phi each polynomial coefficients or a table like a joint's (soft_motion,
    poly7/5/3, hold), or ``points = [[t, x, y, phi], ...]`` (a clamped cubic spline per axis)."""
    if "points" in spec:
        if any(k in spec for k in ("x", "y", "phi")):
            raise ScenarioError("platform: a holonomic platform gives either points or x, y, phi, not both")
        return _points(spec, "[t, x, y, phi]", duration, PoseWaypoints)
    parts = []
    for axis in ("x", "y", "phi"):
        value = spec.get(axis, [0.0])
        if isinstance(value, dict):
            parts.append(_joint(axis, value, duration, where=f"platform.{axis}."))
        else:
            parts.append(AxisPolynomial(_numbers(value, f"platform.{axis}"), axis))
    return AxisPlatform(*parts)


def _csv_joint(name: str, spec: dict[str, Any], base: Path) -> SampledJoint:
    where = f"joints.{name}."
    file = spec.get("file")
    if not isinstance(file, str):
        raise ScenarioError(f"{where}file must be the path of a CSV file, got {file!r}")
    column = spec.get("column", name)
    time_column = spec.get("time_column", "t")
    if not isinstance(column, str) or not isinstance(time_column, str):
        raise ScenarioError(f"{where}column and time_column must be column names")
    columns = read_csv(base / file, (time_column, column))
    smoothing = _number(spec.get("smoothing", 0.0), where + "smoothing")
    return SampledJoint(columns[time_column], columns[column], smoothing, f"{file}, column {column!r}")


def _joint(
    name: str, spec: dict[str, Any], duration: float, base: Path = Path("."), where: str | None = None
) -> JointTrajectory:
    where = f"joints.{name}." if where is None else where
    kind = spec.get("type", "hold")
    if kind not in JOINT_KEYS:
        hint = _hint(kind, JOINT_KEYS)
        raise ScenarioError(f"{where}type must be one of {', '.join(sorted(JOINT_KEYS))}, got {kind!r}{hint}")
    _check_keys(spec, JOINT_KEYS[kind], where)
    if kind == "hold":
        return Hold(_number(spec.get("value", 0.0), where + "value"))
    if kind == "csv":
        return _csv_joint(name, spec, base)
    if kind == "soft_motion":
        for key in ("goal", "jmax", "amax", "vmax"):
            if key not in spec:
                raise ScenarioError(f"{where}{key} is missing")
        args = {k: _number(spec[k], where + k, positive=k in ("jmax", "amax", "vmax")) for k in spec if k != "type"}
        return soft_motion(
            args.get("start", 0.0), args["goal"], jmax=args["jmax"], amax=args["amax"], vmax=args["vmax"],
            v0=args.get("v0", 0.0), a0=args.get("a0", 0.0), vf=args.get("vf", 0.0), af=args.get("af", 0.0),
        )  # fmt: skip
    order = {"poly7": 4, "poly5": 3, "poly3": 2}[kind]
    bounds = []
    for key in ("start", "goal"):
        values = _numbers(spec.get(key, [0.0]), where + key)
        if len(values) > order:
            raise ScenarioError(f"{where}{key} gives {len(values)} values; {kind} takes at most {order}")
        bounds.append(tuple(values + [0.0] * (order - len(values))))
    t0 = _number(spec.get("t0", 0.0), where + "t0")
    tf = _number(spec.get("tf", duration), where + "tf")
    return {"poly7": poly7, "poly5": poly5, "poly3": poly3}[kind](t0, tf, bounds[0], bounds[1])


def _payload(spec: dict[str, Any]) -> Payload:
    _check_keys(spec, PAYLOAD_KEYS, "payload.")
    if "mass" not in spec:
        raise ScenarioError("payload.mass is missing")
    mass = _number(spec["mass"], "payload.mass")
    if mass < 0:
        raise ScenarioError(f"payload.mass must be zero or positive, got {mass!r}")
    link = spec.get("link")
    if link is not None and not isinstance(link, str):
        raise ScenarioError(f"payload.link must be a frame name, got {link!r}")
    com = _numbers(spec.get("com", [0.0, 0.0, 0.0]), "payload.com")
    if len(com) != 3:
        raise ScenarioError(f"payload.com must be [x, y, z] [m], got {com}")
    inertia = _numbers(spec.get("inertia", [0.0, 0.0, 0.0]), "payload.inertia")
    if len(inertia) not in (3, 6):
        raise ScenarioError(f"payload.inertia must be [ixx, iyy, izz] or [ixx, ixy, ixz, iyy, iyz, izz], got {inertia}")
    if len(inertia) == 3:
        inertia = [inertia[0], 0.0, 0.0, inertia[1], 0.0, inertia[2]]
    return Payload(mass, link, (com[0], com[1], com[2]), tuple(inertia))  # type: ignore[arg-type]


def load_scenario(
    path: str | Path, *, max_samples: int | None = None, robot_options: dict[str, Any] | None = None
) -> Scenario:
    """Parse and check a scenario file; every problem is a :class:`ScenarioError` (or another MobmanError).

    ``max_samples``: the largest time grid allowed (default :data:`mobman.motion.MAX_SAMPLES`).
    ``robot_options``: top-level robot keys (:data:`ROBOT_KEYS`: wheels, wheel_radius, track...) that replace
    the file's (the command line's ``--wheels``...).
    """
    path = Path(path)
    return scenario_from_data(scenario_data(path, robot_options), path.parent, str(path), max_samples=max_samples)


def scenario_data(path: Path, robot_options: dict[str, Any] | None = None) -> dict[str, Any]:
    """A scenario file's tables with ``robot_options`` (:data:`ROBOT_KEYS`) in place of the file's own."""
    data = read_toml(path)
    for key, value in (robot_options or {}).items():
        if key not in ROBOT_KEYS:
            raise ScenarioError(f"{key} is not a robot option; robot options are {', '.join(sorted(ROBOT_KEYS))}")
        data[key] = list(value) if isinstance(value, tuple) else value
    return data


def read_toml(path: Path) -> dict[str, Any]:
    """The tables of a TOML file, or a :class:`ScenarioError` naming the file."""
    where = shown(str(path))
    if "\0" in str(path):
        raise ScenarioError(f"scenario path {where} contains a NUL byte")
    try:
        if not stat.S_ISREG(path.stat().st_mode):  # a FIFO or a device would block or never end
            what = "a directory" if path.is_dir() else "not a regular file"
            raise ScenarioError(f"cannot read scenario {where}: it is {what}")
        with open(path, "rb") as fh:
            raw = fh.read(MAX_SCENARIO_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario {where}: {exc.strerror or exc}") from exc
    if len(raw) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"scenario {where} has more than {MAX_SCENARIO_BYTES} bytes, the limit")
    try:
        return tomllib.loads(raw.decode("utf-8-sig"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path} is not valid TOML: {str(exc).splitlines()[0][:200]}") from exc
    except RecursionError:
        raise ScenarioError(f"{path} is not a usable scenario: its arrays or tables are nested too deeply") from None


RobotOptions = tuple[tuple[str, Any], ...]
"""Keyword arguments of :func:`mobman.robot.robot.load_robot` as sorted (key, value) pairs (hashable, for caches)."""
RobotLoader = Callable[[str | Path | None, RobotOptions], Robot]


def _load_robot(source: str | Path | None, options: RobotOptions) -> Robot:
    return load_robot(source, **dict(options))


ROBOT_KEYS = {
    "wheels",
    "reference_offset",
    "wheel_radius",
    "track",
    "passive",
    "end_effector",
    "couplings",
    "joint_friction",
    "base",
    "roller_angles",
    "redundancy",
}
"""Top-level scenario keys passed to :func:`mobman.robot.robot.load_robot`."""


def _robot_options(data: dict[str, Any]) -> RobotOptions:
    options: dict[str, Any] = {}
    for key in ("wheels", "passive"):
        if key in data:
            value = data[key]
            if not isinstance(value, list) or not all(isinstance(w, str) for w in value):
                raise ScenarioError(f"{key} must be a list of joint names, got {shown(value)}")
            options[key] = tuple(value)
    for key in ("reference_offset", "wheel_radius", "track"):
        if key in data:
            options[key] = _number(data[key], key, positive=key != "reference_offset")
    ground = data.get("ground")
    if isinstance(ground, dict) and "contacts" in ground:
        options["contacts"] = _contacts(ground["contacts"])
    if "end_effector" in data:
        if not isinstance(data["end_effector"], str):
            raise ScenarioError(f"end_effector must be a frame name, got {shown(data['end_effector'])}")
        options["end_effector"] = data["end_effector"]
    if "couplings" in data:
        options["couplings"] = _couplings(_table(data["couplings"], "couplings"))
    options.update(base_options(data))
    if "joint_friction" in data:
        if not isinstance(data["joint_friction"], bool):
            raise ScenarioError(f"joint_friction must be true or false, got {shown(data['joint_friction'])}")
        if not data["joint_friction"]:
            options["joint_friction"] = False
    return tuple(sorted(options.items()))


def base_options(data: dict[str, Any]) -> dict[str, Any]:
    """``base = "mecanum"`` and ``roller_angles = { wheel_joint = 45.0, ... }`` [deg] as load_robot's keywords."""
    from mobman.robot.bases import BASE_KINDS, REDUNDANCY

    options: dict[str, Any] = {}
    if "base" in data:
        if data["base"] not in BASE_KINDS:
            raise ScenarioError(f"base must be one of {', '.join(BASE_KINDS)}, got {shown(data['base'])}")
        options["base"] = data["base"]
    if "roller_angles" in data:
        table = _table(data["roller_angles"], "roller_angles")
        options["roller_angles"] = tuple(sorted((str(k), _number(v, f"roller_angles.{k}")) for k, v in table.items()))
    if "redundancy" in data:
        if data["redundancy"] not in REDUNDANCY:
            raise ScenarioError(f"redundancy must be one of {', '.join(REDUNDANCY)}, got {shown(data['redundancy'])}")
        options["redundancy"] = data["redundancy"]
    if "skid_steer" in data:  # [skid_steer]: checked by mobman.robot.skid_friction
        options["skid"] = tuple(sorted(_table(data["skid_steer"], "skid_steer").items()))
    return options


def _couplings(table: dict[str, Any]) -> tuple[tuple[str, str, float, float], ...]:
    """``[couplings] follower = { leader = "...", multiplier = 1.0, offset = 0.0 }`` as load_robot's entries."""
    out = []
    for follower, spec in table.items():
        where = f"couplings.{follower}"
        spec = _table(spec, where)
        _check_keys(spec, COUPLING_KEYS, f"{where}.")
        leader = spec.get("leader")
        if not isinstance(leader, str):
            raise ScenarioError(f"{where}.leader must be a joint name, got {shown(leader)}")
        multiplier = _number(spec.get("multiplier", 1.0), f"{where}.multiplier")
        offset = _number(spec.get("offset", 0.0), f"{where}.offset")
        out.append((follower, leader, multiplier, offset))
    return tuple(out)


def _contacts(value: Any) -> tuple[str | tuple[float, float], ...]:
    """``[ground] contacts``: link names or [x, y] points in the root link's frame [m]."""
    if not isinstance(value, list):
        raise ScenarioError(f"ground.contacts must be a list of link names or [x, y] points, got {shown(value)}")
    out: list[str | tuple[float, float]] = []
    for i, item in enumerate(value):
        if isinstance(item, str):
            out.append(item)
        elif isinstance(item, list) and len(item) == 2:
            x, y = (_number(v, f"ground.contacts[{i}][{k}]") for k, v in enumerate(item))
            out.append((x, y))
        else:
            raise ScenarioError(f"ground.contacts[{i}] must be a link name or an [x, y] point [m], got {shown(item)}")
    return tuple(out)


def scenario_from_data(
    data: dict[str, Any],
    base: Path,
    source: str,
    robot_loader: RobotLoader = _load_robot,
    max_samples: int | None = None,
) -> Scenario:
    """Check a scenario given as tables (as :func:`load_scenario` reads them) and build it.

    Args:
        data: the scenario's tables.
        base: the folder that relative paths (URDF, CSV files) are taken from.
        source: where the data came from (for messages).
        robot_loader: ``(None for the paper's robot | name | URDF path, wheels) -> Robot``; a sweep
            passes a cached one.
        max_samples: the largest time grid allowed (default :data:`mobman.motion.MAX_SAMPLES`).
    """
    _check_keys(data, TOP_KEYS, "")
    robot_name = data.get("robot", "paper")
    if not isinstance(robot_name, str):
        raise ScenarioError(f"robot must be a string (a name or a URDF path), got {robot_name!r}")
    options = _robot_options(data)
    if robot_name == "paper":
        robot = robot_loader(None, options)
    else:
        candidate = (base / robot_name) if robot_name.endswith(".urdf") else robot_name
        robot = robot_loader(candidate, options)
    payload = None
    if "payload" in data:
        payload = _payload(_table(data["payload"], "payload"))
        robot = attach_payload(robot, payload)
    if "limits" in data:
        robot = _with_limits(robot, _table(data["limits"], "limits"))
    time_spec = _table(data.get("time", {}), "time")
    _check_keys(time_spec, TIME_KEYS, "time.")
    if "duration" not in time_spec:
        raise ScenarioError("time.duration is missing")
    duration = _number(time_spec["duration"], "time.duration", positive=True)
    dt = _number(time_spec.get("dt", 0.01), "time.dt", positive=True)
    try:
        t = time_grid(duration, dt, MAX_SAMPLES if max_samples is None else max_samples)
    except TrajectoryError as exc:  # a time grid without a motion is the file's mistake (a budget is the run's)
        raise ScenarioError(f"time: {exc}") from None
    check_motion(len(t), robot.model.nv, robot.name)
    try:
        platform = _platform(_table(data.get("platform", {"type": "polynomial"}), "platform"), robot, duration)
    except (TrajectoryError, SingularKinematicsError) as exc:  # the trajectory layer's: say where
        raise type(exc)(f"platform: {exc}") from None
    joint_specs = _table(data.get("joints", {}), "joints")
    for name in joint_specs:
        if name not in robot.arm_joints:
            raise ScenarioError(f"joints.{name}: {robot.name} has no actuated joint {name!r}{_joint_hint(name, robot)}")
    joints: list[JointTrajectory] = []
    warnings = []
    held: list[tuple[str, float]] = []
    cut_off = []
    spec = _table(data.get("platform", {}), "platform")
    kind = spec.get("type")
    end = platform_end(platform)
    if end is not None and end > duration + CUT_OFF_TOL:
        cut_off.append(CutOff("platform", end, duration, "platform"))
        warnings.append(cut_off[-1].text)
    if kind in ("path", "waypoints") and (note := near_axle_note(robot)) is not None:
        warnings.append(f"platform: {note}")
    if kind in ("holonomic", "polynomial"):  # an axis left out holds 0, said beside the joints that hold still
        units = {"x": "m", "y": "m", "phi": "rad"}
        held += [(f"platform {a} [{units[a]}]", 0.0) for a in units if a not in spec and "points" not in spec]
    for name in robot.arm_joints:
        if name not in joint_specs:
            held.append((name, robot.hold_value(name)))
            joints.append(Hold(held[-1][1]))
            continue
        try:
            joint = _joint(name, _table(joint_specs[name], f"joints.{name}"), duration, base)
        except TrajectoryError as exc:
            raise TrajectoryError(f"joints.{name}: {exc}") from None
        joints.append(joint)
        end = _end_time(joint)
        if isinstance(joint, SampledJoint) and (joint.t0 > CUT_OFF_TOL or joint.tf < duration - CUT_OFF_TOL):
            warnings.append(
                f"joints.{name}: its samples cover [{joint.t0:g}, {joint.tf:g}] s, not the scenario's "
                f"[0, {duration:g}] s: outside them it continues with its boundary acceleration"
            )
        if end is not None and end > duration + CUT_OFF_TOL:
            cut_off.append(CutOff(name, end, duration))
            warnings.append(cut_off[-1].text)
    check = _table(data.get("check", {}), "check")
    _check_keys(check, CHECK_KEYS, "check.")
    tolerance = _number(check.get("slip_tolerance", SLIP_TOLERANCE), "check.slip_tolerance", positive=True)
    outputs = _table(data.get("outputs", {}), "outputs")
    _check_keys(outputs, OUTPUT_KEYS, "outputs.")
    flags = {}
    for key in sorted(OUTPUT_KEYS):
        value = outputs.get(key, _OUTPUT_DEFAULTS[key])
        if not isinstance(value, bool):
            raise ScenarioError(f"outputs.{key} must be true or false, got {value!r}")
        flags[key] = value
    try:
        mu = parse_ground(data.get("ground"))
        given_mu = isinstance(data.get("ground"), dict) and "mu" in data["ground"]
        check_sliding_friction(robot, mu, "ground.mu" if given_mu else "ground.mu (its default)")
    except MobmanError as exc:
        raise ScenarioError(str(exc)) from None
    no_effort, no_velocity = robot.unlimited_actuators()
    if no_effort or no_velocity:
        gaps = [f"no effort limit: {', '.join(no_effort)}" if no_effort else "",
                f"no velocity limit: {', '.join(no_velocity)}" if no_velocity else ""]  # fmt: skip
        lock = (", or name passive the joints no motor drives (passive = [...]: HSR's bumpers)"
                if robot.lockable((*no_effort, *no_velocity)) else "")  # fmt: skip
        warnings.append(f"the URDF gives {'; '.join(g for g in gaps if g)}: these are not checked (unlimited); give "
                        f"them in [limits]{lock}")  # fmt: skip
    return Scenario(
        robot, t, platform, tuple(joints), tolerance, source, flags["figures"], flags["animation"], payload,
        tuple(warnings), mu, tuple(held), cut_off=tuple(cut_off), svg=flags["svg"],
    )  # fmt: skip


def _with_limits(robot: Robot, table: dict[str, Any]) -> Robot:
    """``robot`` with the limits of a scenario's ``[limits]`` table (one sub-table per actuator)."""
    for name, spec in table.items():
        where = f"limits.{name}"
        if name not in robot.actuators:
            raise ScenarioError(f"{where}: {robot.name} has no actuator {name!r}{_actuator_hint(name, robot)}")
        spec = _table(spec, where)
        _check_keys(spec, LIMIT_KEYS, where + ".")
        if not spec:
            raise ScenarioError(f"{where} gives no limit; give any of {', '.join(LIMIT_NAMES)}")
        values = {k: _number(spec[k], f"{where}.{k}", positive=k in ("velocity", "effort")) for k in spec}
        try:
            robot = robot.with_limits({name: GivenLimits(**values)})
        except MobmanError as exc:  # its messages start with the actuator's name
            raise ScenarioError(f"limits.{exc}") from None
    return robot


def _actuator_hint(name: str, robot: Robot) -> str:
    """Why ``name`` is not one of ``robot``'s actuators, and which names are: one clause for the error line."""
    kind = dict(robot.joint_kinds).get(name)
    if kind is not None:
        return f": it is {'a ' if kind == 'locked caster' else ''}{kind} (locked), not an actuator"
    columns = tuple(layout(robot).arm)
    if name in columns and name not in robot.arm_joints:
        joint = robot.arm_joints[columns.index(name)]
        return f"; {name} is the paper's symbol (and result-file column) of joint {joint!r}: write [limits.{joint}]"
    close = difflib.get_close_matches(name, robot.actuators, n=1)
    if close:
        return f"; did you mean {close[0]!r}?"
    listed = ", ".join(robot.actuators[:MAX_LISTED_JOINTS])
    if len(robot.actuators) > MAX_LISTED_JOINTS:
        listed += f" and {len(robot.actuators) - MAX_LISTED_JOINTS} more (mobman info lists them)"
    return f"; its actuators are {listed}"


MAX_LISTED_JOINTS = 12
"""An unknown joint's error lists at most this many of the robot's joints (``mobman info`` lists them all)."""


def _joint_hint(name: str, robot: Robot) -> str:
    """Why ``name`` is not one of ``robot``'s arm joints, and which names are: one clause for the error line."""
    joints = tuple(robot.arm_joints)
    columns = tuple(layout(robot).arm)
    if name in columns and name not in joints:  # the paper's theta_i: the result file's column of joint_i
        joint = joints[columns.index(name)]
        return f"; {name} is the paper's symbol (and result-file column) of joint {joint!r}: write [joints.{joint}]"
    for c in robot.couplings:
        if c.follower == name:
            return f"; it follows {c.leader!r} ({c.source}, multiplier {c.multiplier:g}): move {c.leader!r}"
    if name in (w.joint for w in robot.wheels):
        return "; it is a driven wheel: its motion follows from the platform's (Eq. (2))"
    close = difflib.get_close_matches(name, joints, n=1)
    if close:
        return f"; did you mean {close[0]!r}?"
    if not joints:
        return "; it has no arm joints"
    listed = ", ".join(joints[:MAX_LISTED_JOINTS])
    if len(joints) > MAX_LISTED_JOINTS:
        listed += f" and {len(joints) - MAX_LISTED_JOINTS} more (mobman info lists them)"
    return f"; its arm joints are {listed}"


def platform_end(platform: PlatformMotion) -> float | None:
    """When a platform motion's own plan ends [s]: its axes' profiles (a holonomic platform), its points or
    timeline (``tf``, or a path's), its span; None for one defined at every time (polynomials)."""
    parts = getattr(platform, "parts", None)
    if parts is not None:
        ends = [end for part in parts if (end := _end_time(part)) is not None]
        return max(ends) if ends else None
    inner = getattr(platform, "path", None)
    for source in (platform, inner):
        if source is not None and getattr(source, "tf", None) is not None:
            return float(np.max(getattr(source, "tf")))  # noqa: B009
    span = getattr(platform, "span", None)
    return None if span is None else float(span[1])


def _end_time(joint: JointTrajectory) -> float | None:
    """When a joint trajectory ends [s]: a profile's duration, a polynomial's or a sample set's tf."""
    if hasattr(joint, "durations"):
        return float(getattr(joint, "duration"))  # noqa: B009 (a SoftMotion; the protocol has no duration)
    end = getattr(joint, "tf", None)
    return None if end is None else float(np.max(end))
