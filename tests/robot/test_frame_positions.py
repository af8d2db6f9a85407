"""frame_positions (NumPy over a whole motion) against Pinocchio's own forward kinematics, state by state."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mobman import load_robot
from mobman.dynamics.inverse import end_effector_positions
from mobman.robot.frames import frame_positions

TOL = 1e-12  # [m]


def _reference(model: pin.Model, frame: str, q: np.ndarray) -> np.ndarray:
    data = model.createData()
    fid = model.getFrameId(frame)
    out = []
    for qi in q:
        pin.framesForwardKinematics(model, data, qi)
        out.append(data.oMf[fid].translation.copy())
    return np.array(out)


def _configurations(model: pin.Model, rng: np.random.Generator, n: int = 50) -> np.ndarray:
    return np.array([pin.integrate(model, pin.neutral(model), rng.uniform(-3, 3, model.nv)) for _ in range(n)])


@pytest.mark.parametrize("source", [None, "tiago_no_hand"])
def test_frames_match_pinocchio(source, rng):
    robot = load_robot(source) if source else load_robot()
    for model in (robot.reduced_model, robot.model):  # prismatic torso, revolute arm, continuous wheels, planar root
        q = _configurations(model, rng)
        for frame in (robot.end_effector, robot.wheels[1].joint):
            np.testing.assert_allclose(frame_positions(model, frame, q), _reference(model, frame, q), atol=TOL, rtol=0)
    q = _configurations(robot.reduced_model, rng)
    expected = _reference(robot.reduced_model, robot.end_effector, q)
    np.testing.assert_allclose(end_effector_positions(robot, q), expected, atol=TOL, rtol=0)


def test_unaligned_and_unsupported_joints(rng):
    """Revolute and prismatic joints about arbitrary axes; a spherical joint takes the per-state loop."""
    model = pin.Model()
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    a = model.addJoint(0, pin.JointModelRevoluteUnaligned(axis), pin.SE3(pin.utils.rotate("y", 0.4), np.ones(3)), "a")
    b = model.addJoint(a, pin.JointModelPrismaticUnaligned(axis[::-1]), pin.SE3(np.eye(3), np.array([0.5, 0, 0])), "b")
    c = model.addJoint(b, pin.JointModelRUBX(), pin.SE3(pin.utils.rotate("z", 1.0), np.array([0, 0.3, 0])), "c")
    model.addFrame(pin.Frame("tip", c, 0, pin.SE3(np.eye(3), np.array([0.1, 0.2, 0.3])), pin.FrameType.OP_FRAME))
    s = model.addJoint(c, pin.JointModelSpherical(), pin.SE3(np.eye(3), np.array([0.2, 0, 0])), "s")
    model.addFrame(pin.Frame("after_ball", s, 0, pin.SE3(np.eye(3), np.array([0.0, 0.4, 0.0])), pin.FrameType.OP_FRAME))
    q = _configurations(model, rng)
    for frame in ("tip", "after_ball"):
        np.testing.assert_allclose(frame_positions(model, frame, q), _reference(model, frame, q), atol=TOL, rtol=0)
