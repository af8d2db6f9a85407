"""Scenario files with ROS tables: ``[source]`` (a recorded run) and ``[trajectory]`` (a JointTrajectory).

```toml
robot = "tiago_no_hand"
[source]                       # the motion is a recorded run (docs/ros2.md): no [time], [platform], [joints]
bag = "run1"                   # rosbag2 directory, relative to the scenario
joint_topic = "/joint_states"  # optional, as the options of mobman torques --bag
odom_topic = "/odom"
start = 2.0                    # window [s after the first stamp]
end = 12.0
smoothing = "spline"           # or "savgol", with window = 0.1 [s]; lam = ... for the spline
```

```toml
robot = "tiago_no_hand"
[trajectory]                   # the arm's motion: a JointTrajectory (docs/ros2.md)
file = "arm.yaml"              # YAML as ros2 topic echo prints it, or a bag
topic = "/arm_controller/joint_trajectory"   # in a bag (default: its only JointTrajectory topic)
message = 0                    # which message (default the first)
[time]                         # optional: default the points and steps of at most 0.01 s between them
```

```toml
[platform]
type = "twist"                 # a TwistStamped timeline (or "ros_path": a stamped nav_msgs/Path)
file = "cmd_vel.yaml"          # YAML documents or a bag (topic = ... to choose)
start = [0.0, 0.0, 0.0]        # twist: x_F, y_F, phi at the first stamp
```

The rest of the file is an ordinary scenario (:mod:`mobman.files.scenario`): the
robot, payload, [check], [outputs], [ground]; with [trajectory] also
[platform] and the [joints] the trajectory does not move.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from mobman.analysis.verdicts import CutOff
from mobman.errors import BudgetError, ScenarioError, shown
from mobman.files.scenario import Scenario, scenario_data, scenario_from_data
from mobman.motion import MAX_SAMPLES
from mobman.tolerances import CUT_OFF_TOL

SOURCE_KEYS = {"bag", "joint_topic", "odom_topic", "odom_frame", "base_frame", "start", "end", "dt", "smoothing", "lam",
               "window", "max_gap", "ignore", "slip_tolerance"}  # fmt: skip
TRAJECTORY_KEYS = {"file", "topic", "message"}
DEFAULT_DT = 0.01
"""Largest grid step of a [trajectory] scenario without [time] [s] (:func:`point_grid`)."""


def _strings(value: Any, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ScenarioError(f"{where} must be a list of names, got {shown(value)}")
    return tuple(value)


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise ScenarioError(f"{where} must be a finite number, got {shown(value)}")
    return float(value)


def bag_source(spec: dict[str, Any], base: Path) -> Any:
    """A ``[source]`` table as a :class:`mobman.ros.recording.BagSource`."""
    from mobman.ros.recording import BagSource
    from mobman.ros.resample import paired_smoothing

    for key in spec:
        if key not in SOURCE_KEYS:
            raise ScenarioError(f"unknown key source.{shown(key)}; expected one of {', '.join(sorted(SOURCE_KEYS))}")
    if not isinstance(spec.get("bag"), str):
        raise ScenarioError(f"source.bag must be the path of a rosbag2, got {shown(spec.get('bag'))}")
    options: dict[str, Any] = {}
    for key in ("joint_topic", "odom_topic", "odom_frame", "base_frame"):
        if key in spec:
            if not isinstance(spec[key], str):
                raise ScenarioError(f"source.{key} must be a name, got {shown(spec[key])}")
            options[key] = spec[key]
    for key in ("start", "end", "dt", "max_gap", "slip_tolerance"):
        if key in spec:
            options[key] = _number(spec[key], f"source.{key}")
    if "ignore" in spec:
        options["ignore"] = _strings(spec["ignore"], "source.ignore")
    method = spec.get("smoothing", "spline")
    lam = _number(spec["lam"], "source.lam") if "lam" in spec else None
    window = _number(spec["window"], "source.window") if "window" in spec else None
    names = ("source.smoothing", "source.lam", "source.window")
    return BagSource(base / spec["bag"], smoothing=paired_smoothing(method, lam, window, names), **options)


BASE_JOINT_STILL = 1e-9
"""A base joint whose positions in a trajectory span less than this [rad] does not move."""


def _without_base_joints(points: Any, robot: Any, file: str, platform: bool) -> tuple[Any, list[str]]:
    """``points`` without the base's wheel and steering joints (``mobman export`` writes them on every base that is
    not a differential drive), and the warning that says so: the platform's motion ([platform]) sets them.

    A trajectory that moves them without a ``[platform]`` is refused: the platform would hold still."""
    base = [k for k, name in enumerate(points.joints) if name in robot.base_joints]
    if not base:
        return points, []
    names = ", ".join(points.joints[k] for k in base)
    span = np.ptp(points.positions[:, base], axis=0)
    if not platform and span.max() > BASE_JOINT_STILL:
        moving = points.joints[base[int(np.argmax(span))]]
        raise ScenarioError(f"trajectory {file} moves the base's joint {moving!r} ({span.max():.4g} rad): the base's "
                            "joints follow from the platform's motion, which this scenario does not give; add "
                            "[platform] (mobman export writes it as cmd_vel.yaml and plan.yaml)")  # fmt: skip
    keep = [k for k in range(len(points.joints)) if k not in base]
    if not keep:
        raise ScenarioError(f"trajectory {file} names only the base's joints ({names}): no arm joint to move")

    def columns(values: Any) -> Any:
        return None if values is None else values[:, keep]

    kept = dataclasses.replace(
        points, joints=tuple(points.joints[k] for k in keep), positions=points.positions[:, keep],
        velocities=columns(points.velocities), accelerations=columns(points.accelerations),
    )  # fmt: skip
    note = f"trajectory {file}: its base joints ({names}) are left out: the platform's motion ([platform]) sets them"
    return kept, [note]


def _with_trajectory(scenario: Scenario, data: dict[str, Any], spec: dict[str, Any], base: Path) -> Scenario:
    from mobman.ros.trajectory import read_joint_trajectory

    where = "trajectory."
    for key in spec:
        if key not in TRAJECTORY_KEYS:
            expected = ", ".join(sorted(TRAJECTORY_KEYS))
            raise ScenarioError(f"unknown key {where}{shown(key)}; expected one of {expected}")
    if not isinstance(spec.get("file"), str):
        raise ScenarioError(f"trajectory.file must be a YAML file or a bag, got {shown(spec.get('file'))}")
    message = spec.get("message", 0)
    if isinstance(message, bool) or not isinstance(message, int):
        raise ScenarioError(f"trajectory.message must be a whole number, got {shown(message)}")
    topic = spec.get("topic")
    points = read_joint_trajectory(base / spec["file"], topic, message)
    robot = scenario.robot
    points, warnings = _without_base_joints(points, robot, spec["file"], "platform" in data)
    warnings = [*scenario.warnings, *warnings]
    listed = data.get("joints", {})
    for name in points.joints:
        if name not in robot.arm_joints:
            wheel = " (a wheel: drive the platform with [platform])" if name in (w.joint for w in robot.wheels) else ""
            raise ScenarioError(f"trajectory {spec['file']}: joint {name!r} is not an actuated arm joint of "
                                f"{robot.name}'s URDF{wheel}")  # fmt: skip
        if name in listed:
            raise ScenarioError(f"joints.{name}: the trajectory moves {name} already")
    t, p, v, a = points.t, points.positions, points.velocities, points.accelerations
    if t[0] > 0:  # ros2_control starts from the robot's state, which a file does not hold: at rest at the first point
        t = np.concatenate([[0.0], t])
        p = np.vstack([p[:1], p])
        v = None if v is None else np.vstack([np.zeros_like(v[:1]), v])
        a = None if a is None else np.vstack([np.zeros_like(a[:1]), a])
        warnings.append(f"trajectory {spec['file']}: its first point is at t={points.t[0]:g} s; before it the arm "
                        "starts at rest at the first point's positions (a guess: the controller starts from the "
                        "robot's state)")  # fmt: skip
    if v is None:
        raise ScenarioError(
            f"trajectory {spec['file']} gives positions only: the controller joins them by straight lines whose "
            "velocity jumps at every point (infinite accelerations, unbounded efforts); give velocities too "
            "(a time-parameterised trajectory)"
        )
    spline = dataclasses.replace(points, t=t, positions=p, velocities=v, accelerations=a).spline(
        f"trajectory {spec['file']}"
    )
    joints = list(scenario.joints)
    for k, name in enumerate(points.joints):
        joints[robot.arm_joints.index(name)] = spline.axis(k)
    if spline.tf > scenario.t[-1] + 1e-9:
        warnings.append(f"trajectory {spec['file']} lasts until t={spline.tf:g} s, beyond the scenario's "
                        f"{scenario.t[-1]:g} s: it is cut off")  # fmt: skip
    return dataclasses.replace(scenario, joints=tuple(joints), warnings=tuple(warnings), sampled_check=False)


PLATFORM_KEYS = {"twist": {"type", "file", "topic", "start"}, "ros_path": {"type", "file", "topic"}}
"""ROS platform types of a scenario's [platform]: a TwistStamped timeline, a stamped nav_msgs/Path."""


def ros_platform_motion(spec: dict[str, Any], base: Path, robot: Any) -> Any:
    """A [platform] table of type "twist" or "ros_path" as a platform motion (:mod:`mobman.ros.base_path`)."""
    from mobman.ros.base_path import read_path, read_twists

    kind = spec["type"]
    for key in spec:
        if key not in PLATFORM_KEYS[kind]:
            expected = ", ".join(sorted(PLATFORM_KEYS[kind]))
            raise ScenarioError(f"unknown key platform.{shown(key)} of a {kind} platform; expected one of {expected}")
    if not isinstance(spec.get("file"), str):
        raise ScenarioError(f"platform.file must be a YAML file or a bag, got {shown(spec.get('file'))}")
    topic = spec.get("topic")
    if topic is not None and not isinstance(topic, str):
        raise ScenarioError(f"platform.topic must be a topic name, got {shown(topic)}")
    if kind == "ros_path":
        return read_path(base / spec["file"], topic, robot)
    start = spec.get("start", [0.0, 0.0, 0.0])
    if not isinstance(start, list) or len(start) != 3:
        raise ScenarioError(f"platform.start must be [x_F, y_F, phi], got {shown(start)}")
    pose0 = tuple(_number(v, f"platform.start[{i}]") for i, v in enumerate(start))
    return read_twists(base / spec["file"], topic, robot, pose0)  # type: ignore[arg-type]


def point_grid(t: np.ndarray, max_samples: int) -> np.ndarray:
    """0 (when the points start later), the points' times, and each interval cut into equal steps of at most
    :data:`DEFAULT_DT`: every step lies inside one segment, where the motion is one polynomial."""
    knots = np.concatenate([[0.0], t]) if t[0] > 0 else np.asarray(t, dtype=float)
    steps = np.maximum(1, np.ceil(np.diff(knots) / DEFAULT_DT - 1e-9)).astype(int)
    if steps.sum() + 1 > max_samples:
        raise BudgetError("time samples", float(steps.sum() + 1), max_samples, "--max-samples")
    parts = [knots[i] + (knots[i + 1] - knots[i]) * np.arange(n) / n for i, n in enumerate(steps)]
    return np.concatenate([*parts, knots[-1:]])


def load_any_scenario(
    path: str | Path, *, max_samples: int | None = None, robot_options: dict[str, Any] | None = None
) -> tuple[Scenario, Any]:
    """A scenario file, with its ROS tables: (the scenario, the recording of its [source] or None).

    ``robot_options``: robot keys that replace the file's, as :func:`mobman.files.scenario.load_scenario` takes.
    """
    path = Path(path)
    data = scenario_data(path, robot_options)
    base = path.parent
    if "source" in data:
        from mobman.ros.recording import load_recording
        from mobman.ros.run import recording_scenario

        for key in ("time", "platform", "joints", "trajectory"):
            if key in data:
                raise ScenarioError(f"[{key}] cannot go with [source]: the recorded run is the motion")
        if not isinstance(data["source"], dict):
            raise ScenarioError(f"source must be a table, got {shown(data['source'])}")
        source = bag_source(data["source"], base)
        rest = {k: v for k, v in data.items() if k != "source"}
        rest["time"] = {"duration": 1.0, "dt": 0.5}  # parses the rest; the recording's own grid replaces it
        rest.setdefault("check", {"slip_tolerance": source.slip_tolerance})
        scenario = scenario_from_data(rest, base, str(path), max_samples=max_samples)
        recording = load_recording(source, scenario.robot, max_samples=max_samples)
        return recording_scenario(recording, scenario), recording
    table = data.get("platform")
    ros_type = isinstance(table, dict) and table.get("type") in PLATFORM_KEYS
    platform_spec: dict[str, Any] | None = table if ros_type else None
    ros_platform = platform_spec is not None
    if "trajectory" in data or platform_spec is not None:
        spec: dict[str, Any] | None = data.get("trajectory")
        if spec is not None and not isinstance(spec, dict):
            raise ScenarioError(f"trajectory must be a table, got {shown(spec)}")
        rest = {k: v for k, v in data.items() if k != "trajectory" and not (k == "platform" and ros_platform)}
        grid = None
        platform = None
        if platform_spec is not None:
            platform = ros_platform_motion(platform_spec, base, scenario_from_data(
                {**rest, "time": {"duration": 1.0, "dt": 0.5}}, base, str(path)).robot)  # the robot, for l_G
        if "time" not in rest and spec is None:
            end = platform.span[1]  # type: ignore[union-attr]
            steps = max(1, int(np.ceil(end / DEFAULT_DT - 1e-9)))  # a whole number of steps: the grid ends there
            rest["time"] = {"duration": end, "dt": end / steps}
        elif "time" not in rest and spec is not None:
            from mobman.ros.trajectory import read_joint_trajectory

            file = spec.get("file")
            if not isinstance(file, str):
                raise ScenarioError(f"trajectory.file must be a YAML file or a bag, got {shown(file)}")
            message = spec.get("message", 0)
            points = read_joint_trajectory(base / file, spec.get("topic"), message if isinstance(message, int) else 0)
            grid = point_grid(points.t, MAX_SAMPLES if max_samples is None else max_samples)
            rest["time"] = {"duration": float(grid[-1]), "dt": float(grid[-1])}  # parses the rest; grid replaces it
        scenario = scenario_from_data(rest, base, str(path), max_samples=max_samples)
        if grid is not None:
            scenario = dataclasses.replace(scenario, t=grid)
        if platform is not None and platform_spec is not None:
            lo, hi = platform.span
            if scenario.t[0] < lo - 1e-9 or scenario.t[-1] > hi + 1e-9:
                raise ScenarioError(f"platform {platform_spec.get('file')}: it covers [{lo:g}, {hi:g}] s, the "
                                    f"scenario [{scenario.t[0]:g}, {scenario.t[-1]:g}] s")  # fmt: skip
            scenario = dataclasses.replace(scenario, platform=platform, sampled_check=False)
            if hi > scenario.t[-1] + CUT_OFF_TOL:  # a timeline longer than the scenario: cut off, said
                cut = CutOff("platform", hi, float(scenario.t[-1]), f"platform {platform_spec.get('file')}")
                scenario = dataclasses.replace(scenario, cut_off=(*scenario.cut_off, cut),
                                               warnings=(*scenario.warnings, cut.text))  # fmt: skip
        if spec is not None:
            scenario = _with_trajectory(scenario, data, spec, base)
        return scenario, None
    return scenario_from_data(data, base, str(path), max_samples=max_samples), None
