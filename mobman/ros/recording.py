"""A recorded run (a rosbag2) as a mobman motion: joint states and odometry, checked, smoothed, on a grid.

Read: ``sensor_msgs/msg/JointState`` (arm and wheel joints; their efforts
when recorded) and the platform's pose, from ``nav_msgs/msg/Odometry`` or
from ``tf2_msgs/msg/TFMessage`` (the transform odom -> base frame). Each
signal's stamps are checked (:func:`mobman.ros.resample.clean_stamps`), it is
smoothed and differentiated (:class:`mobman.ros.resample.SmoothSignal`) and
the motion is sampled on a uniform grid from the window's start (t = 0).

The platform pose: the odometry gives the pose of its child frame (a frame
of the URDF fixed to the root link, default the root link); F's pose is that
pose composed with the inverse of the frame's placement in F's frame, so
phi_F = yaw - dyaw and p_F = p - R(phi_F) d for the frame's planar offset d.
Wheel joint positions and efforts are turned into mobman's convention (a
positive rate rolls the wheel forward) with the sign of the joint axis.

Handled, and said in the notes: messages out of order (sorted), repeated
stamps (the first kept), short gaps (bridged), joints the URDF locks
(passive, casters: left out). Refused in one line naming the topic and the
time: a missing topic, a joint the URDF does not have (unless ignored), a
clock jump, a gap longer than ``max_gap``, a signal that starts after or
ends before the others by more than ``max_gap`` (choose the window with
``start``/``end``). An arm joint never recorded is held at 0, with a warning.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import mobman.memory as memory
from mobman.errors import ScenarioError, TrajectoryError, shown
from mobman.motion import MAX_SAMPLES, Hold, time_grid
from mobman.robot import Robot
from mobman.ros.bag import read_messages, stamp_seconds
from mobman.ros.resample import DEFAULT_MAX_GAP, Smoothing, SmoothSignal, check_gaps, clean_stamps
from mobman.trajectories import PlatformMotion

Arr = NDArray[np.float64]
JOINT_STATE = "sensor_msgs/msg/JointState"
ODOMETRY = "nav_msgs/msg/Odometry"
TF = "tf2_msgs/msg/TFMessage"
DEFAULT_SLIP_TOLERANCE = 0.01
"""A recorded run's default no-slip tolerance [m/s]: sideways speed of the axle, and the wheel encoders'
rim speed against the odometry's (a measured, smoothed motion is never exact to 1e-9)."""
EDGE = 0.2
"""Samples this far [s] beyond the window are smoothed with it, so that the window's ends are not the fit's."""


@dataclass(frozen=True)
class BagSource:
    """Where and how to read a recorded run.

    Attributes:
        bag: the rosbag2 directory (or its .db3 / .mcap file).
        joint_topic: the JointState topic.
        odom_topic: the Odometry topic, or a TFMessage topic ("/tf") to read odom_frame -> base_frame.
        odom_frame, base_frame: the transform read from /tf (base_frame default: the URDF's root link).
        start, end: the window [s after the first stamp]; None: where every signal is present.
        dt: the grid step [s]; None: the joint topic's median period.
        smoothing: the smoother; max_gap: the longest gap bridged [s].
        ignore: joint names on the topic that the URDF does not have, to be left out.
        slip_tolerance: [m/s] for the lateral residual and the wheel encoders.
    """

    bag: Path
    joint_topic: str = "/joint_states"
    odom_topic: str = "/odom"
    odom_frame: str = "odom"
    base_frame: str | None = None
    start: float | None = None
    end: float | None = None
    dt: float | None = None
    smoothing: Smoothing = field(default_factory=Smoothing)
    max_gap: float = DEFAULT_MAX_GAP
    ignore: tuple[str, ...] = ()
    slip_tolerance: float = DEFAULT_SLIP_TOLERANCE


@dataclass(frozen=True)
class Signal:
    """Samples of one quantity: checked stamps [s from the origin] and values; ``topic`` names it."""

    topic: str
    t: Arr
    y: Arr


@dataclass(frozen=True)
class Recording:
    """A recorded run read back.

    Attributes:
        robot, t: the robot and the uniform grid [s from the window's start].
        platform: F's pose as a smooth trajectory; joints: each arm joint's, in the robot's order.
        window: (start, end) [s after the bag's first stamp]; dt: the grid step [s].
        measured_effort: {actuator: (N,) recorded effort on the grid [N m or N], NaN where not recorded}.
        encoder_rate: (N, 2) left and right wheel rates from the encoders [rad/s] (another base: (N, k) of its
            ground wheels, ``robot.wheels``, as joint rates), or None.
        notes: what was read and how (for the summary); warnings: what mobman guessed.
        source: the bag, for messages; smoothing: how the signals were smoothed.
    """

    robot: Robot
    t: Arr
    platform: PlatformMotion
    joints: tuple[Any, ...]
    window: tuple[float, float]
    dt: float
    measured_effort: dict[str, Arr]
    encoder_rate: Arr | None
    notes: tuple[str, ...]
    warnings: tuple[str, ...]
    source: str
    slip_tolerance: float


class SmoothPlatform(PlatformMotion):
    """x_F, y_F and the unwrapped phi, each a :class:`SmoothSignal`."""

    def __init__(self, parts: tuple[SmoothSignal, SmoothSignal, SmoothSignal]) -> None:
        self.parts = parts

    def at(self, t: Any) -> tuple[Arr, Arr, Arr]:
        samples = [p.at(t) for p in self.parts]
        return tuple(np.hstack([s[k] for s in samples]) for k in range(3))  # type: ignore[return-value]


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def wheel_signs(robot: Robot) -> tuple[float, float]:
    """+1 where a positive joint rate rolls the wheel forward, -1 where it rolls it back (from the joint axis)."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    signs = []
    for wheel in robot.wheels:
        jid = model.getJointId(wheel.joint)
        J = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        column = J[3:, model.joints[jid].idx_v]  # the spin axis in the root's frame at q = neutral
        signs.append(1.0 if column[1] >= 0 else -1.0)
    return signs[0], signs[1]


def _frame_offset(robot: Robot, frame: str | None) -> tuple[str, float, float, float, str | None]:
    """(frame used, dx, dy, dyaw) of the odometry's child frame in F's frame, and a note when it is a guess."""
    model = robot.reduced_model
    name = frame or robot.root_link
    note = None
    if not model.existFrame(name):
        note = f"the odometry's frame {name!r} is not in the URDF: taken as its root link {robot.root_link!r}"
        name = robot.root_link
    placement = model.frames[model.getFrameId(name)]
    if placement.parentJoint != 1:
        raise ScenarioError(
            f"the odometry's frame {name!r} moves with joint {model.names[placement.parentJoint]!r}: "
            "it must be fixed to the platform"
        )
    m = placement.placement
    dyaw = math.atan2(m.rotation[1, 0], m.rotation[0, 0])
    return name, float(m.translation[0]), float(m.translation[1]), dyaw, note


def _pose_samples(source: BagSource, messages: list[Any], topic: str, kind: str, base: str) -> tuple[Arr, ...]:
    """(stamps, received, x, y, yaw) of the platform frame, from Odometry or TF messages."""
    rows = []
    for item in messages:
        msg = item.message
        if kind == ODOMETRY:
            p, o = msg.pose.pose.position, msg.pose.pose.orientation
            rows.append((stamp_seconds(msg.header.stamp), item.received, p.x, p.y, _yaw(o)))
            continue
        for tf in msg.transforms:
            if tf.header.frame_id.lstrip("/") == source.odom_frame and tf.child_frame_id.lstrip("/") == base:
                p, o = tf.transform.translation, tf.transform.rotation
                rows.append((stamp_seconds(tf.header.stamp), item.received, p.x, p.y, _yaw(o)))
    if not rows:
        raise ScenarioError(f"{topic} has no transform {source.odom_frame} -> {base} (--odom-frame, --base-frame)")
    return tuple(np.array(c, dtype=float) for c in zip(*rows))


def _joint_rows(
    robot: Robot, source: BagSource, messages: list[Any], origin: float
) -> tuple[dict[str, list[tuple]], list[str]]:
    """{joint: [(stamp, received, position, effort)]} of the URDF's joints, and notes of the ones left out."""
    wheels = {w.joint for w in robot.wheels}
    known = set(robot.arm_joints) | wheels | set(robot.base_joints)  # another base's steering joints too
    left_out = set(robot.locked) | set(source.ignore)
    followers = {c.follower: c for c in robot.couplings}  # <mimic>: their positions follow their leaders'
    rows: dict[str, list[tuple]] = {}
    skipped: set[str] = set()
    followed: dict[str, float] = {}  # follower: largest |q_follower - (multiplier q_leader + offset)| recorded
    for item in messages:
        msg = item.message
        stamp = stamp_seconds(msg.header.stamp)
        names = list(msg.name)
        pos, eff = np.asarray(msg.position, dtype=float), np.asarray(msg.effort, dtype=float)
        if len(pos) != len(names):
            raise ScenarioError(
                f"{source.joint_topic}: the message at t={stamp - origin:.6g} s names {len(names)} joints but gives "
                f"{len(pos)} positions (sensor_msgs/JointState needs one position per name)"
            )
        for k, name in enumerate(names):
            if name not in known:
                if name in followers and name not in source.ignore:
                    c = followers[name]
                    gap = 0.0
                    if c.leader in names and k < len(pos) and names.index(c.leader) < len(pos):
                        gap = abs(float(pos[k]) - (c.multiplier * float(pos[names.index(c.leader)]) + c.offset))
                    followed[name] = max(followed.get(name, 0.0), gap)
                    continue
                if name in left_out:
                    skipped.add(name)
                    continue
                hint = " (a joint the URDF locks)" if name in dict(robot.joint_kinds) else ""
                raise ScenarioError(
                    f"{source.joint_topic}: joint {name!r} (at t={stamp - origin:.6g} s) is not an actuated joint of "
                    f"{robot.name}'s URDF{hint}; --ignore-joint {name} leaves it out"
                )
            if k >= len(pos):
                continue
            effort = float(eff[k]) if len(eff) == len(names) else math.nan
            rows.setdefault(name, []).append((stamp, item.received, float(pos[k]), effort))
    notes = [f"{source.joint_topic}: left out {', '.join(sorted(skipped))} (locked or ignored)"] if skipped else []
    for name, gap in sorted(followed.items()):
        c = followers[name]
        unit = robot.actuator_units(c.leader).position  # a <mimic> joins joints of the same kind
        notes.append(f"{source.joint_topic}: left out {name}, which follows {c.leader} ({c.source}: "
                     f"{c.multiplier:g} x {c.leader} + {c.offset:g}); the recording's {name} differs from that by "
                     f"up to {gap:.3g} {unit}")  # fmt: skip
    return rows, notes


def _check_ignored(source: BagSource, messages: list[Any]) -> None:
    """A joint to leave out that the topic never names is a misspelling (it would leave nothing out): refused."""
    named = {name for item in messages for name in item.message.name}
    for name in source.ignore:
        if name not in named:
            close = difflib.get_close_matches(name, sorted(named), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ScenarioError(f"joint {shown(name)} is to be left out (--ignore-joint), but {source.joint_topic} "
                                f"never names it{hint}")  # fmt: skip


def _window(signals: dict[str, Signal], source: BagSource) -> tuple[float, float]:
    starts = {k: float(s.t[0]) for k, s in signals.items()}
    ends = {k: float(s.t[-1]) for k, s in signals.items()}
    first, last = min(starts.values()), max(ends.values())
    start = max(starts.values()) if source.start is None else source.start
    end = min(ends.values()) if source.end is None else source.end
    for key, s in signals.items():
        if source.start is None and starts[key] - first > source.max_gap:
            raise TrajectoryError(
                f"{s.topic}: first appears at t={starts[key]:.6g} s, {starts[key] - first:.6g} s after the first "
                f"message: the run would lose its start; give --start {starts[key]:.6g} or later"
            )
        if source.end is None and last - ends[key] > source.max_gap:
            raise TrajectoryError(
                f"{s.topic}: stops at t={ends[key]:.6g} s, {last - ends[key]:.6g} s before the last message; "
                f"give --end {ends[key]:.6g} or earlier"
            )
        if starts[key] > start + 1e-9 or ends[key] < end - 1e-9:
            raise TrajectoryError(
                f"{s.topic}: its messages cover [{starts[key]:.6g}, {ends[key]:.6g}] s, not the window "
                f"[{start:.6g}, {end:.6g}] s"
            )
    if not end > start:
        raise TrajectoryError(f"the time window [{start:.6g}, {end:.6g}] s is empty")
    return start, end


def _signal(topic: str, stamps: Arr, received: Arr, values: Arr, origin: float, max_gap: float, notes: list[str]):  # type: ignore[no-untyped-def]
    checked = clean_stamps(topic, stamps - origin, received - origin, max_gap)
    notes.extend(checked.notes)
    return Signal(topic, checked.t, values[checked.order])


def _choose_topic(topics: dict[str, str], source: BagSource) -> tuple[str, str, list[str]]:
    """The platform topic and its type; falls back from a missing /odom to /tf (said in a note)."""
    topic = source.odom_topic
    if topic in topics:
        return topic, topics[topic], []
    if topic == "/odom" and "/tf" in topics:
        return "/tf", topics["/tf"], [f"no /odom in the bag: the platform's pose is read from /tf ({source.odom_frame} "
                                      "-> base frame)"]  # fmt: skip
    return topic, ODOMETRY, []


def require_recordable(robot: Robot) -> None:
    """One line refusing a recorded run of a skid-steer base, said before any bag is read: its wheels slide
    sideways to turn, so neither the odometry's path nor the encoders' rates give a rolling motion."""
    if robot.base_kind == "skid_steer":
        raise ScenarioError(
            "torques of a recorded run (--bag, [source]) do not support skid_steer bases: their wheels slide "
            "sideways to turn, so neither the odometry's path nor the encoders' rates give the rolling motion the "
            "recording is checked against"
        )


def load_recording(source: BagSource, robot: Robot, max_samples: int | None = None) -> Recording:
    """Read, check and smooth a recorded run of ``robot`` (see the module docstring for what is refused).

    A skid-steer base is refused before the bag is opened (:func:`require_recordable`). On any other base the
    platform's x_F, y_F and phi are each smoothed from the odometry on their own (a mecanum or caster base's
    heading is not its path's tangent), and the encoders of every ground wheel are compared.
    """
    from mobman.ros.bag import bag_topics

    require_recordable(robot)
    topics = bag_topics(source.bag)
    notes: list[str] = []
    warnings: list[str] = []
    pose_topic, pose_type, more = _choose_topic(topics, source)
    notes += more
    wanted = {source.joint_topic: (JOINT_STATE,), pose_topic: (ODOMETRY, TF)}
    if source.joint_topic == pose_topic:
        raise ScenarioError(f"the joint topic and the platform topic are both {pose_topic}")
    messages = read_messages(source.bag, wanted)
    pose_type = topics[pose_topic]
    frame, dx, dy, dyaw, note = _frame_offset(robot, source.base_frame if pose_type == TF else None)
    if pose_type == ODOMETRY and messages[pose_topic]:
        child = messages[pose_topic][0].message.child_frame_id.lstrip("/")
        if source.base_frame is not None and source.base_frame.lstrip("/") != child:
            raise ScenarioError(f"base frame {shown(source.base_frame)} (--base-frame) names the /tf transform to "
                                f"read, but {pose_topic} is nav_msgs/Odometry, whose child frame is {child!r}: "
                                "drop it, or read a /tf topic (--odom-topic /tf)")  # fmt: skip
        frame, dx, dy, dyaw, note = _frame_offset(robot, child or None)
    if note:
        warnings.append(note)
    for topic, items in messages.items():
        if not items:
            raise ScenarioError(f"bag {shown(str(source.bag))}: topic {topic} has no messages")
    js, odom = messages[source.joint_topic], messages[pose_topic]
    origin = min(stamp_seconds(js[0].message.header.stamp), _first_stamp(odom[0].message, pose_type))
    stamps, received, x, y, yaw = _pose_samples(source, odom, pose_topic, pose_type, frame)
    signals: dict[str, Signal] = {}
    phi = np.unwrap(yaw) - dyaw
    xf = x - np.cos(phi) * dx + np.sin(phi) * dy
    yf = y - np.sin(phi) * dx - np.cos(phi) * dy
    pose = _signal(pose_topic, stamps, received, np.stack([xf, yf, phi], -1), origin, source.max_gap, notes)
    signals["platform"] = pose
    rows, more = _joint_rows(robot, source, js, origin)
    notes += more
    _check_ignored(source, js)
    for name, samples in rows.items():
        arr = np.array(samples, dtype=float)
        where = f"{source.joint_topic} ({name})"
        signals[name] = _signal(where, arr[:, 0], arr[:, 1], arr[:, 2:], origin, source.max_gap, notes)
    start, end = _window(signals, source)
    for sig in signals.values():
        notes.extend(check_gaps(sig.topic, sig.t, start - EDGE, end + EDGE, source.max_gap))
    periods = np.diff(signals[next(iter(rows))].t) if rows else np.diff(pose.t)
    dt = source.dt if source.dt is not None else round(float(np.median(periods)), 6)
    grid = time_grid(end - start, dt, MAX_SAMPLES if max_samples is None else max_samples)
    memory.check_motion(len(grid), robot.model.nv, f"the recorded run of {robot.name}")
    smoothing = source.smoothing

    def smooth(sig: Signal, column: int, sign: float = 1.0) -> SmoothSignal:
        keep = (sig.t >= start - EDGE) & (sig.t <= end + EDGE)
        return SmoothSignal(sig.t[keep] - start, sign * sig.y[keep, column], grid, smoothing, sig.topic)

    parts = (smooth(pose, 0), smooth(pose, 1), smooth(pose, 2))
    described = [f"x_F {parts[0].description}", f"y_F {parts[1].description}", f"phi {parts[2].description}"]
    joints: list[Any] = []
    for name in robot.arm_joints:
        if name in rows:
            joints.append(smooth(signals[name], 0))
            described.append(f"{name} {joints[-1].description}")
        else:
            joints.append(Hold(0.0))
            warnings.append(f"{source.joint_topic} never gives joint {name!r}: it is held at 0 (a guess)")
    signs = wheel_signs(robot) if robot.is_differential else tuple(1.0 for _ in robot.wheels)  # joint rates there
    sign_of = {w.joint: sign for w, sign in zip(robot.wheels, signs)}
    encoder = None
    if all(w.joint in rows for w in robot.wheels):
        encoder = np.hstack([smooth(signals[w.joint], 0, s).at(grid)[1] for w, s in zip(robot.wheels, signs)])
    else:
        notes.append(f"{source.joint_topic} has no wheel joints: the wheel encoders are not compared")
    measured: dict[str, Arr] = {}
    for name in robot.actuators:
        got = signals.get(name)
        if got is None or not np.isfinite(got.y[:, 1]).any():
            continue
        ok = np.isfinite(got.y[:, 1])
        sign = sign_of.get(name, 1.0)
        measured[name] = sign * np.interp(grid + start, got.t[ok], got.y[ok, 1], left=np.nan, right=np.nan)
    method = (
        "cubic smoothing spline (scipy make_smoothing_spline)" if smoothing.method == "spline"
        else "Savitzky-Golay (scipy savgol_filter) on a cubic resampling"
    )  # fmt: skip
    notes[:0] = [
        f"recorded run {source.bag}: {source.joint_topic} ({JOINT_STATE}) and {pose_topic} ({pose_type}, "
        f"frame {frame!r})",
        f"window [{start:.6g}, {end:.6g}] s after the first stamp, on a grid of dt={dt:g} s "
        f"({'given' if source.dt is not None else 'the joint topic median period'}); t=0 at the window's start",
        f"smoothing: {method}; {'; '.join(described)}",
    ]
    return Recording(robot, grid, SmoothPlatform(parts), tuple(joints), (start, end), dt, measured, encoder,
                     tuple(notes), tuple(warnings), str(source.bag), source.slip_tolerance)  # fmt: skip


def _first_stamp(message: Any, kind: str) -> float:
    if kind == ODOMETRY:
        return stamp_seconds(message.header.stamp)
    stamps = [stamp_seconds(tf.header.stamp) for tf in message.transforms]
    return min(stamps) if stamps else math.inf
