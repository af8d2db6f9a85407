"""Bags written from known motions for the ROS tests (rosbags' own writer and message types)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

EPOCH = 1_700_000_000.0
"""Bag times start here [s since the epoch]: a recording's clock is wall time."""


def _quaternion(yaw: float):  # type: ignore[no-untyped-def]
    return 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def run_messages(robot, result, *, noise=0.0, effort_noise=0.0, gaps=(), rng=None, efforts=True,
                 wheel_scale=(1.0, 1.0), stamp_shift=None, drop_joints=(), extra_joints=(),
                 odom_topic="/odom", tf=False, lateral=0.0, time_shift=None):  # type: ignore[no-untyped-def]
    """JointState and Odometry messages of a torque result's motion, one of each per sample.

    noise: standard deviation added to positions [rad, m]; effort_noise: to efforts [N m]; gaps: (t0, t1)
    intervals [s] with no message; wheel_scale: factors on the encoder angles (a slipping wheel);
    stamp_shift(t) -> the header stamp offset [s] (a clock jump); time_shift(t) -> an offset of header and bag
    time alike [s] (a pause in the recording); lateral: sideways drift speed of the
    odometry [m/s] (a base that slides).
    """
    from mobman.ros.bag import Outgoing, split_seconds, typestore

    ts = typestore()
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    rng = rng or np.random.default_rng(0)
    m = result.motion
    arm = list(robot.arm_joints)
    wheels = [w.joint for w in robot.wheels]
    out = []
    for i, t in enumerate(m.t):
        if any(a <= t < b for a, b in gaps):
            continue
        shift = stamp_shift(t) if stamp_shift is not None else 0.0
        later = time_shift(t) if time_shift is not None else 0.0  # header and bag time alike: a pause
        t = t + later
        sec, nsec = split_seconds(EPOCH + t + shift)
        header = Header(stamp=Time(sec=sec, nanosec=nsec), frame_id="")
        names = [*wheels, *[j for j in arm if j not in drop_joints], *extra_joints]
        pos, eff = [], []
        for name in names:
            if name in wheels:
                k = wheels.index(name)
                pos.append(result.wheel_angle[i, k] * wheel_scale[k])
                eff.append(result.tau[i, k])
            elif name in arm:
                k = arm.index(name)
                pos.append(m.q[i, 3 + k])
                eff.append(result.tau[i, 2 + k])
            else:
                pos.append(0.0)
                eff.append(0.0)
        pos = np.array(pos) + noise * rng.standard_normal(len(pos))
        eff = np.array(eff) + effort_noise * rng.standard_normal(len(eff))
        js = T["sensor_msgs/msg/JointState"](header=header, name=names, position=pos,
                                              velocity=np.zeros(0), effort=eff if efforts else np.zeros(0))
        out.append(Outgoing("/joint_states", "sensor_msgs/msg/JointState", EPOCH + t, js))
        x, y, phi = m.q[i, :3] + noise * rng.standard_normal(3)
        x, y = x - lateral * t * math.sin(phi), y + lateral * t * math.cos(phi)
        qx, qy, qz, qw = _quaternion(phi)
        pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                                           orientation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw))
        if tf:
            tr = T["geometry_msgs/msg/TransformStamped"](
                header=Header(stamp=header.stamp, frame_id="odom"), child_frame_id=robot.root_link,
                transform=T["geometry_msgs/msg/Transform"](
                    translation=T["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0), rotation=pose.orientation))
            tfm = T["tf2_msgs/msg/TFMessage"](transforms=[tr])
            out.append(Outgoing("/tf", "tf2_msgs/msg/TFMessage", EPOCH + t, tfm))
            continue
        cov = np.zeros(36)
        odom = T["nav_msgs/msg/Odometry"](
            header=Header(stamp=header.stamp, frame_id="odom"), child_frame_id=robot.root_link,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                                                   angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)),
                covariance=cov))
        out.append(Outgoing(odom_topic, "nav_msgs/msg/Odometry", EPOCH + t, odom))
    return out


def write_run_bag(path: Path, robot, result, storage="sqlite3", **options) -> Path:  # type: ignore[no-untyped-def]
    from mobman.ros.bag import write_bag

    write_bag(path, run_messages(robot, result, **options), storage)
    return path
