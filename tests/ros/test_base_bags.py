"""Recorded runs (--bag, [source]) on bases that are not a differential drive.

A mecanum base that drives sideways while turning, logged as JointState (every wheel, the arm) and Odometry
by rosbags' writer here, gives back its motion (x, y and heading each from the odometry, not a heading along
the path's tangent, which a sideways motion does not have) and its efforts; a skid-steer base is refused with
the reason before the bag is opened (the code before refused every such base, and only after reading the bag).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from mobman.dynamics.inverse import torques
from mobman.errors import ScenarioError
from mobman.motion import JointMotions, sample_motion
from mobman.robot.robot import load_robot
from mobman.ros.recording import BagSource, load_recording
from mobman.ros.run import run_bag
from mobman.trajectories.platform import PolynomialPlatform
from mobman.trajectories.polynomial import poly5
from tests.support import base_urdfs as bu
from tests.support.ros_bags import EPOCH
from tests.support.urdfs import write

INTERIOR = 0.3
"""[s] The tight bands hold inside [INTERIOR, T - INTERIOR]: at the ends the smoothing continues by a local fit."""


def _load(tmp_path, text, **options):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(write(tmp_path, text), **options)


def _bag(path, robot, result):  # type: ignore[no-untyped-def]
    """JointState (base joints, arm; positions and efforts) and Odometry of the root link, one each per sample."""
    from mobman.ros.bag import Outgoing, split_seconds, typestore, write_bag

    T = typestore().types
    Time, Header, Vector3 = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"], T["geometry_msgs/msg/Vector3"]
    m, n_motors = result.motion, len(robot.base_actuators)
    names = [*robot.base_joints, *robot.arm_joints]
    out = []
    for i, t in enumerate(m.t):
        sec, nsec = split_seconds(EPOCH + t)
        header = Header(stamp=Time(sec=sec, nanosec=nsec), frame_id="")
        effort = [result.tau[i, robot.actuators.index(j)] for j in names]
        pos = np.concatenate([result.wheel_angle[i], m.q[i, 3:]])
        js = T["sensor_msgs/msg/JointState"](header=header, name=names, position=pos, velocity=np.zeros(0),
                                              effort=np.array(effort))  # fmt: skip
        out.append(Outgoing("/joint_states", "sensor_msgs/msg/JointState", EPOCH + t, js))
        x, y, phi = m.q[i, :3]
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(phi / 2), w=math.cos(phi / 2)),
        )
        cov = np.zeros(36)
        still = T["geometry_msgs/msg/Twist"](linear=Vector3(x=0.0, y=0.0, z=0.0), angular=Vector3(x=0.0, y=0.0, z=0.0))
        odom = T["nav_msgs/msg/Odometry"](
            header=Header(stamp=header.stamp, frame_id="odom"), child_frame_id=robot.root_link,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=still, covariance=cov))  # fmt: skip
        out.append(Outgoing("/odom", "nav_msgs/msg/Odometry", EPOCH + t, odom))
    assert n_motors == 4
    write_bag(path, out, "sqlite3")
    return path


def test_a_mecanum_run_driving_sideways_gives_back_its_motion_and_efforts(tmp_path):
    robot = _load(tmp_path, bu.mecanum_urdf(), base="mecanum")
    # sideways (y) while turning, barely ahead: the heading is nowhere near the path's tangent
    platform = PolynomialPlatform([0.0, 0.0, 0.02, -0.005], [0.0, 0.0, 0.15, -0.05], [0.0, 0.0, 0.12, -0.04])
    t = np.linspace(0.0, 2.0, 201)
    rest = (0.0, 0.0, 0.0)
    joints = JointMotions([poly5(0.0, 2.0, rest, (0.2 * (k + 1), 0.0, 0.0)) for k in range(len(robot.arm_joints))])
    result = torques(robot, sample_motion(platform, joints, t))
    recording = load_recording(BagSource(_bag(tmp_path / "run", robot, result)), robot)
    run = run_bag(recording)
    got, truth = run.result.motion, result.motion
    inside = (got.t > INTERIOR) & (got.t < got.t[-1] - INTERIOR)
    assert np.max(np.abs(got.q - truth.q)) < 1e-4
    assert np.max(np.abs(got.q_dot - truth.q_dot)[inside]) < 2e-3
    heading_of_path = np.arctan2(truth.q_dot[inside, 1], truth.q_dot[inside, 0])
    assert np.max(np.abs(heading_of_path - truth.q[inside, 2])) > 1.0  # a tangent heading would be this wrong
    peaks = np.max(np.abs(result.tau), axis=0)
    for row in run.comparison:  # the bag carries the model's efforts: measured - model within the smoothing
        k = robot.actuators.index(row.name)
        assert row.rms <= 5e-3 * peaks[k] + 1e-3, row
    assert len(run.comparison) == len(robot.actuators)
    assert run.encoders is not None and not run.encoders.slips  # every wheel's encoder against the odometry


def test_a_recorded_run_of_a_skid_steer_base_is_refused_before_the_bag_is_read(tmp_path):
    robot = _load(tmp_path, bu.skid_steer_urdf(), base="skid_steer")
    missing = tmp_path / "no_such_bag"  # reading it would fail with another message: the refusal comes first
    with pytest.raises(ScenarioError, match="do not support skid_steer bases: their wheels slide sideways"):
        load_recording(BagSource(missing), robot)
