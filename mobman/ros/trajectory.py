"""Trajectories in and out: trajectory_msgs/JointTrajectory, geometry_msgs/TwistStamped timelines, nav_msgs/Path.

Out (:func:`export_messages`): a motion (a result file of ``mobman torques``
or ``retime``) as

- ``/joint_trajectory`` (trajectory_msgs/msg/JointTrajectory, one message):
  the arm joints' positions, velocities and accelerations at every sample,
  time_from_start = t - t_0 rounded to the nanosecond, header stamp 0 (a
  joint_trajectory_controller starts it on receipt);
- ``/cmd_vel`` (geometry_msgs/msg/TwistStamped, one per sample): linear.x
  the axle midpoint's forward speed u = x_F_dot cos phi + y_F_dot sin phi
  [m/s], angular.z = phi_dot [rad/s], what a diff_drive_controller takes;
  on another base (mecanum, steered, caster, skid-steer) the root link's velocity in its own frame
  (vx, vy, omega): linear.x = x_dot cos phi + y_dot sin phi, linear.y = -x_dot sin phi + y_dot cos phi
  [m/s], angular.z = phi_dot [rad/s], what a holonomic base's controller takes, and the joint trajectory
  also carries every wheel and steering joint (after the arm's: angle, rate and acceleration of the file's
  ``<joint>``, ``<joint>_dot``, ``<joint>_ddot`` columns);
- ``/plan`` (nav_msgs/msg/Path, one message): the root link's pose in
  ``odom`` at every sample, stamped with t.

In (:func:`read_joint_trajectory`): a JointTrajectory from a bag topic or from
YAML as ``ros2 topic echo`` prints it, as a
:class:`mobman.ros.interpolation.PointTrajectory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mobman.errors import OutputError, ScenarioError, shown
from mobman.ros.interpolation import PointTrajectory

Arr = NDArray[np.float64]
JOINT_TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
PATH = "nav_msgs/msg/Path"
TOPICS = {"/joint_trajectory": JOINT_TRAJECTORY, "/cmd_vel": TWIST_STAMPED, "/plan": PATH}
"""The topics :func:`export_messages` writes, and their types."""
YAML_FILES = {"/joint_trajectory": "joint_trajectory.yaml", "/cmd_vel": "cmd_vel.yaml", "/plan": "plan.yaml"}


@dataclass(frozen=True)
class ExportedMotion:
    """What is exported: times [s], the arm joints' names and (N, n) p, v, a, F's pose and rates (N, 3) or None
    (a ``mobman plan`` profile: joints only)."""

    t: Arr
    joints: tuple[str, ...]
    positions: Arr
    velocities: Arr
    accelerations: Arr
    pose: Arr | None = None
    rates: Arr | None = None
    holonomic: bool = False
    """cmd_vel carries the sideways speed too (a base that is not a differential drive)."""


def motion_of_plan(columns: dict[str, Arr], joints: tuple[str, ...], where: str, robot: Any = None) -> ExportedMotion:
    """A ``mobman plan --csv`` profile (columns axis_i, axis_i_dot, axis_i_ddot) with axis i named ``joints[i]``.

    ``robot`` (``--robot``): each name must be one of its arm joints (a misspelt one is refused with a hint).
    """
    n = len(joints)
    if len(set(joints)) != n:
        raise ScenarioError(f"--joints names a joint twice: {' '.join(joints)}")
    if robot is not None:
        from mobman.files.scenario import _joint_hint

        for name in joints:
            if name not in robot.arm_joints:
                raise ScenarioError(f"--joints: {robot.name} has no arm joint {shown(name)}{_joint_hint(name, robot)}")
    axes = sorted({int(k.split("_")[1]) for k in columns if k.startswith("axis_") and k.split("_")[1].isdigit()})
    if axes != list(range(1, n + 1)):
        raise ScenarioError(f"{where} has {len(axes)} axes (axis_1 ...), --joints names {n}")
    stack = [np.column_stack([columns[f"axis_{i + 1}{s}"] for i in range(n)]) for s in ("", "_dot", "_ddot")]
    for suffix, values in zip(("", "_dot", "_ddot"), stack):
        bad = np.argwhere(~np.isfinite(values))
        if bad.size:
            row, axis = (int(k) for k in bad[0])
            raise ScenarioError(f"{where}: axis_{axis + 1}{suffix} is {values[row, axis]} at row {row + 1}: "
                                "not a profile to export")  # fmt: skip
    return ExportedMotion(columns["t"], tuple(joints), stack[0], stack[1], stack[2])


MAX_EXPORT_SECONDS = 2**31 - 1
"""The longest motion a message can time [s]: builtin_interfaces' Duration and Time count seconds in an int32."""


MIN_POINTS = 2
"""The fewest points a trajectory has (one point is a pose, not a motion)."""


def check_export_times(t: Arr, where: str) -> None:
    """Times a trajectory can carry: finite, increasing by at least a nanosecond (the messages' resolution), and
    within :data:`MAX_EXPORT_SECONDS` of the first; a :class:`ScenarioError` naming the row otherwise."""
    t = np.asarray(t, dtype=float)
    if len(t) < MIN_POINTS:  # what a reader of the trajectory (mobman's [trajectory] among them) refuses
        raise ScenarioError(f"{where}: {len(t)} sample(s); a trajectory needs at least {MIN_POINTS}")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise ScenarioError(f"{where}: t is {t[bad[0]]} at row {bad[0] + 1}: times must be finite")
    span = t - t[0]
    far = np.flatnonzero(np.abs(span) > MAX_EXPORT_SECONDS)
    if far.size:
        raise ScenarioError(f"{where}: t = {t[far[0]]:.6g} s at row {far[0] + 1} is more than {MAX_EXPORT_SECONDS} s "
                            "after the first (the messages' int32 seconds)")  # fmt: skip
    ns = np.round(span * 1e9)
    back = np.flatnonzero(np.diff(ns) <= 0)
    if back.size:
        i = int(back[0])
        raise ScenarioError(f"{where}: t = {t[i + 1]:.12g} s at row {i + 2} does not follow t = {t[i]:.12g} s by a "
                            "nanosecond or more: times must increase")  # fmt: skip


def motion_of_result(result: Any) -> ExportedMotion:
    """A :class:`mobman.files.results.ResultFile`'s motion (its layout names the URDF joints)."""
    cols, data = result.layout, result.columns
    base = tuple(cols.base)  # another base's wheels and steering joints: columns named by their joints
    for name in (*cols.arm, "x_F", "y_F", "phi", *base):
        for suffix in ("", "_dot", "_ddot") if name in base else ("_dot", "_ddot"):
            if f"{name}{suffix}" not in data:
                raise ScenarioError(f"{result.path} has no column {name}{suffix}: it is not a mobman motion")
    rows = len(data["t"])

    def stack(names: tuple[str, ...], suffix: str) -> Arr:
        return np.column_stack([data[f"{n}{suffix}"] for n in names]) if names else np.zeros((rows, 0))

    stems = (*cols.arm, *base)
    return ExportedMotion(
        data["t"], (*cols.joints, *base), stack(stems, ""), stack(stems, "_dot"), stack(stems, "_ddot"),
        stack(("x_F", "y_F", "phi"), ""), stack(("x_F", "y_F", "phi"), "_dot"), holonomic=bool(base),
    )  # fmt: skip


def _base_offset(robot: Any) -> tuple[float, float, float]:
    """(dx, dy, dyaw) of the root link in F's frame."""
    model = robot.reduced_model
    frame = model.frames[model.getFrameId(robot.root_link)]
    m = frame.placement
    return float(m.translation[0]), float(m.translation[1]), math.atan2(m.rotation[1, 0], m.rotation[0, 0])


def export_messages(motion: ExportedMotion, robot: Any, frame: str = "odom", where: str = "the motion") -> list[Any]:
    """The motion as :class:`mobman.ros.bag.Outgoing` messages on :data:`TOPICS`, bag times from 0 s (``where``:
    the file, for the error of times the messages cannot carry)."""
    from mobman.ros.bag import Outgoing, split_seconds, typestore

    check_export_times(motion.t, where)
    T = typestore().types
    Time, Duration = T["builtin_interfaces/msg/Time"], T["builtin_interfaces/msg/Duration"]
    Header = T["std_msgs/msg/Header"]
    Vector3 = T["geometry_msgs/msg/Vector3"]
    t = motion.t - motion.t[0]
    points = []
    for i, ti in enumerate(t):
        sec, nsec = split_seconds(float(ti))
        points.append(T["trajectory_msgs/msg/JointTrajectoryPoint"](
            positions=motion.positions[i].copy(), velocities=motion.velocities[i].copy(),
            accelerations=motion.accelerations[i].copy(), effort=np.zeros(0),
            time_from_start=Duration(sec=sec, nanosec=nsec)))  # fmt: skip
    trajectory = T[JOINT_TRAJECTORY](header=Header(stamp=Time(sec=0, nanosec=0), frame_id=""),
                                     joint_names=list(motion.joints), points=points)  # fmt: skip
    out = [Outgoing("/joint_trajectory", JOINT_TRAJECTORY, 0.0, trajectory)]
    if motion.pose is None or motion.rates is None:
        return out
    phi = motion.pose[:, 2]
    forward = motion.rates[:, 0] * np.cos(phi) + motion.rates[:, 1] * np.sin(phi)
    sideways = -motion.rates[:, 0] * np.sin(phi) + motion.rates[:, 1] * np.cos(phi) if motion.holonomic else 0 * phi
    dx, dy, dyaw = _base_offset(robot)
    poses = []
    for i, ti in enumerate(t):
        sec, nsec = split_seconds(float(ti))
        header = Header(stamp=Time(sec=sec, nanosec=nsec), frame_id="")
        twist = T["geometry_msgs/msg/Twist"](linear=Vector3(x=float(forward[i]), y=float(sideways[i]), z=0.0),
                                             angular=Vector3(x=0.0, y=0.0, z=float(motion.rates[i, 2])))  # fmt: skip
        out.append(Outgoing("/cmd_vel", TWIST_STAMPED, float(ti), T[TWIST_STAMPED](header=header, twist=twist)))
        c, s = math.cos(phi[i]), math.sin(phi[i])
        yaw = phi[i] + dyaw
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=motion.pose[i, 0] + c * dx - s * dy,
                                                  y=motion.pose[i, 1] + s * dx + c * dy, z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)))
        poses.append(T["geometry_msgs/msg/PoseStamped"](header=Header(stamp=header.stamp, frame_id=frame), pose=pose))
    out.append(Outgoing("/plan", PATH, 0.0, T[PATH](header=Header(stamp=Time(sec=0, nanosec=0), frame_id=frame),
                                                    poses=poses)))  # fmt: skip
    return out


def to_plain(message: Any) -> Any:
    """A message as YAML-ready dicts and lists, fields in definition order (as ``ros2 topic echo`` prints)."""
    import dataclasses

    if dataclasses.is_dataclass(message):
        return {f.name: to_plain(getattr(message, f.name)) for f in dataclasses.fields(message)
                if not f.name.startswith("__")}  # fmt: skip
    if isinstance(message, np.ndarray):
        return [to_plain(x) for x in message.tolist()]
    if isinstance(message, (list, tuple)):
        return [to_plain(x) for x in message]
    if isinstance(message, float):
        return float(message)
    return message


def yaml_text(messages: list[Any]) -> str:
    """Messages as YAML documents separated by ``---`` (floats in their shortest exact form)."""
    import yaml

    return "".join(yaml.safe_dump(to_plain(m.message), sort_keys=False, default_flow_style=False) + "---\n"
                   for m in messages)  # fmt: skip


STORAGE_SUFFIXES = {".yaml": "yaml", ".yml": "yaml", ".mcap": "mcap", ".db3": "sqlite3"}
"""An output name ending so names a file of that storage: another storage under that name is refused."""


def check_export_name(out: Path, storage: str) -> None:
    """Refuse an output named as a file of another storage (``--out plan.yaml`` with the default sqlite3 would
    be a bag directory called plan.yaml): an :class:`OutputError` naming both."""
    named = STORAGE_SUFFIXES.get(out.suffix.lower())
    if named is not None and named != storage:
        kind = {"yaml": "a YAML", "mcap": "an MCAP", "sqlite3": "a SQLite"}[named]
        writes = "a directory of YAML files" if storage == "yaml" else f"a {storage} bag directory"
        raise OutputError(f"--out {shown(str(out))} ends in {out.suffix}, {kind} file's name, but --format {storage} "
                          f"writes {writes}: give --format {named}, or a name without {out.suffix}")  # fmt: skip


def write_export(motion: ExportedMotion, robot: Any, out: Path, storage: str, where: str = "the motion") -> list[str]:
    """Write the motion's messages: ``storage`` "yaml" (a directory of one file per topic), "sqlite3" or "mcap".

    An ``out`` named as another storage's file (:func:`check_export_name`) is refused before anything is written."""
    check_export_name(out, storage)
    messages = export_messages(motion, robot, where=where)
    if storage == "yaml":
        from mobman.files.output import write_directory

        written = [topic for topic in TOPICS if any(m.topic == topic for m in messages)]
        files = {YAML_FILES[topic]: yaml_text([m for m in messages if m.topic == topic]) for topic in written}
        write_directory(out, files)
        return sorted(files)
    from mobman.ros.bag import write_bag

    write_bag(out, messages, storage)
    return [str(out)]


def _field(doc: Any, key: str, where: str) -> Any:
    if not isinstance(doc, dict) or key not in doc:
        raise ScenarioError(f"{where}: no field {key!r}: not a {JOINT_TRAJECTORY} as ros2 topic echo prints it")
    return doc[key]


def _duration(value: Any, where: str) -> float:
    if isinstance(value, dict) and "sec" in value and "nanosec" in value:
        return float(value["sec"]) + 1e-9 * float(value["nanosec"])
    raise ScenarioError(f"{where}: time_from_start must have sec and nanosec, got {shown(value)}")


@dataclass(frozen=True)
class TrajectoryPoints:
    """A JointTrajectory's joint names and its points' times [s] and p, v, a ((N, n), v and a None when absent)."""

    joints: tuple[str, ...]
    t: Arr
    positions: Arr
    velocities: Arr | None
    accelerations: Arr | None

    def spline(self, source: str) -> PointTrajectory:
        return PointTrajectory(self.t, self.positions, self.velocities, self.accelerations, source)


def _points(joints: list[str], points: list[dict[str, Any]], where: str) -> TrajectoryPoints:
    n = len(joints)
    if len(points) < MIN_POINTS:
        raise ScenarioError(f"{where}: {len(points)} point(s); a trajectory needs at least {MIN_POINTS}")
    times: list[float] = []
    columns: dict[str, list[list[Any]]] = {"positions": [], "velocities": [], "accelerations": []}
    for i, point in enumerate(points):
        here = f"{where}, point {i}"
        times.append(_duration(_field(point, "time_from_start", here), here))
        for key, values in columns.items():
            got = list(point.get(key) or [])
            if got and len(got) != n:
                raise ScenarioError(f"{here}: {len(got)} {key} for {n} joints")
            values.append(got)
    if not all(columns["positions"]):
        raise ScenarioError(f"{where}: every point needs positions")
    arrays: dict[str, Arr | None] = {}
    for key, values in columns.items():
        given = [bool(v) for v in values]
        if all(given):
            arrays[key] = np.array(values, dtype=float)
        elif not any(given):
            arrays[key] = None
        else:
            raise ScenarioError(f"{where}: {key} given at some points only (point {given.index(not given[0])})")
    return TrajectoryPoints(tuple(joints), np.array(times), arrays["positions"], arrays["velocities"],  # type: ignore[arg-type]
                            arrays["accelerations"])  # fmt: skip


def read_documents(path: Path, msgtype: str, topic: str | None, table: str) -> tuple[list[Any], str]:
    """The messages of a YAML file (documents separated by ---) or of a bag topic, as plain dicts, and where from.

    In a bag, ``topic`` None means its one topic of ``msgtype`` (refused when it has none or several); a
    YAML file has no topics: a ``topic`` given for one is refused, named as the scenario's ``[table]`` key.
    The second value names the file, and the topic for a bag, for messages about them.
    """
    where = shown(str(path))
    if path.is_dir() or path.suffix in (".db3", ".mcap"):
        from mobman.ros.bag import bag_topics, read_messages

        if topic is None:
            found = [t for t, kind in bag_topics(path).items() if kind == msgtype]
            if len(found) != 1:
                raise ScenarioError(f"bag {where} has {len(found)} {msgtype} topics ({', '.join(found)}): "
                                    "name one with topic =")  # fmt: skip
            topic = found[0]
        return [to_plain(m.message) for m in read_messages(path, {topic: (msgtype,)})[topic]], f"bag {where}: {topic}"
    import yaml

    if topic is not None:
        raise ScenarioError(f"{table}.topic = {shown(topic)} chooses a topic of a bag, but {where} is a YAML file "
                            "(its messages have no topic): drop it")  # fmt: skip
    try:
        return [d for d in yaml.safe_load_all(path.read_text()) if d is not None], where
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ScenarioError(f"cannot read {where}: {str(exc).splitlines()[0]}") from exc


def read_joint_trajectory(path: Path, topic: str | None = None, index: int = 0) -> TrajectoryPoints:
    """Message ``index`` of a JointTrajectory YAML file (documents separated by ---) or bag topic."""
    path = Path(path)
    docs, source = read_documents(path, JOINT_TRAJECTORY, topic, "trajectory")
    if not 0 <= index < len(docs):
        raise ScenarioError(f"{source} has {len(docs)} message(s), no message {index}")
    where = shown(str(path))
    doc = docs[index]
    joints = _field(doc, "joint_names", where)
    if not isinstance(joints, list) or not all(isinstance(j, str) for j in joints) or not joints:
        raise ScenarioError(f"{where}: joint_names must be a non-empty list of names, got {shown(joints)}")
    return _points(joints, list(_field(doc, "points", where)), where)
