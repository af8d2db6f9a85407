"""Payloads: the torques change as the Lagrangian with the payload's mass added says."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from mobman.dynamics.inverse import torques, wheel_solution
from mobman.errors import MobmanError, RobotError
from mobman.files.scenario import ScenarioError, load_scenario, read_toml, scenario_from_data
from mobman.robot.payload import Payload, attach_payload
from tests.support.symbolic_paper import derive, symbolic_torques

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
MASS = 2.5  # [kg]
TOL = 1e-9  # [N m], [kg], [kg m^2]: symbolic against Pinocchio
FD_STEP = 1e-6  # [rad, m]
FD_TOL = 1e-6  # [N m]: central differences of the potential energy


def _paper_case(payload: dict | None) -> dict:
    data = read_toml(EXAMPLES / "paper.toml")
    if payload is not None:
        data["payload"] = payload
    return data


def _symbolic_torques(sym: dict, motion) -> np.ndarray:
    return symbolic_torques(sym, motion.q, motion.q_dot, motion.q_ddot)


def test_payload_at_end_of_link_2_matches_the_lagrangian_with_the_point_mass(robot, rng):
    loaded = attach_payload(robot, Payload(MASS))  # the default link: the end effector, the end of link 2
    sym = derive(MASS)
    model = loaded.reduced_model
    data = model.createData()
    for _ in range(30):
        q, v = rng.uniform(-3, 3, 5), rng.uniform(-2, 2, 5)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        np.testing.assert_allclose(m, np.array(sym["M"](q, v), dtype=float), atol=TOL, rtol=0)
        h = pin.rnea(model, data, q, v, np.zeros(5))
        np.testing.assert_allclose(h, np.array(sym["V"](q, v), dtype=float).ravel(), atol=TOL, rtol=0)


def test_payload_changes_the_hub_torques_as_the_closed_form_says():
    bare = load_scenario(EXAMPLES / "paper.toml")
    loaded = scenario_from_data(_paper_case({"mass": MASS}), EXAMPLES, "paper + payload")
    motion = bare.motion()
    tau0, tau1 = torques(bare.robot, motion).tau, torques(loaded.robot, motion).tau
    expected0, expected1 = _symbolic_torques(derive(), motion), _symbolic_torques(derive(MASS), motion)
    np.testing.assert_allclose(tau1, expected1, atol=TOL, rtol=0)
    np.testing.assert_allclose(tau1 - tau0, expected1 - expected0, atol=TOL, rtol=0)
    assert np.max(np.abs(tau1[:, 2:] - tau0[:, 2:])) > 0.1  # the payload matters: hub torques move by > 0.1 N m


def test_both_formulations_carry_the_payload(robot):
    scenario = scenario_from_data(_paper_case({"mass": MASS, "com": [0.05, 0.02, 0.0]}), EXAMPLES, "paper + payload")
    motion = scenario.motion()
    a = torques(scenario.robot, motion).tau
    b = wheel_solution(scenario.robot, motion).tau
    np.testing.assert_allclose(b, a, atol=TOL, rtol=0)
    assert robot.model.inertias[robot.model.getJointId("joint_2")].mass == pytest.approx(3.5, abs=TOL)  # unchanged


def test_payload_on_a_3d_arm_adds_its_weight_to_the_hub_torques():
    """At rest the extra torque is d(m g z_payload)/dq, z from the bare robot's kinematics (central differences)."""
    data = read_toml(EXAMPLES / "tiago_arc.toml")
    com = np.array([0.03, -0.02, 0.08])
    bare = scenario_from_data(data, EXAMPLES, "tiago")
    loaded = scenario_from_data({**data, "payload": {"mass": MASS, "com": com.tolist()}}, EXAMPLES, "tiago")
    robot = bare.robot
    model, data_ = robot.reduced_model, robot.reduced_model.createData()
    frame = model.getFrameId(robot.end_effector)
    q = bare.motion().q[50]
    zeros = np.zeros(model.nv)
    extra = pin.rnea(loaded.robot.reduced_model, loaded.robot.reduced_model.createData(), q, zeros, zeros)
    extra -= pin.rnea(model, data_, q, zeros, zeros)

    def potential(qq: np.ndarray) -> float:
        pin.framesForwardKinematics(model, data_, qq)
        return MASS * 9.81 * float((data_.oMf[frame].act(com))[2])

    for i in range(3, model.nv):
        step = np.zeros(model.nv)
        step[i] = FD_STEP
        expected = (potential(q + step) - potential(q - step)) / (2 * FD_STEP)
        assert extra[i] == pytest.approx(expected, abs=FD_TOL)
    assert np.max(np.abs(extra[3:])) > 1.0  # [N m]: the weight is felt


@pytest.mark.parametrize(
    ("payload", "message"),
    [
        ({"link": "link_2"}, "payload.mass is missing"),
        ({"mass": -1.0}, "payload.mass must be zero or positive"),
        ({"mass": 1.0, "masss": 2}, "did you mean 'mass'"),
        ({"mass": 1.0, "com": [0.0, 1.0]}, "payload.com must be [x, y, z]"),
        ({"mass": 1.0, "inertia": [1.0, 2.0]}, "payload.inertia must be"),
        ({"mass": 1.0, "inertia": [1.0, -2.0, 1.0]}, "positive semi-definite"),
        ({"mass": 1.0, "link": "link_3"}, "did you mean 'link_2'"),
        ({"mass": 1.0, "link": 3}, "payload.link must be a frame name"),
        ("heavy", "payload must be a table"),
    ],
)
def test_bad_payloads_are_clear_errors(payload, message):
    with pytest.raises(MobmanError, match=message.replace("[", r"\[").replace("]", r"\]")):
        scenario_from_data(_paper_case(payload), EXAMPLES, "paper + bad payload")


def test_attach_payload_checks_its_arguments(robot):
    with pytest.raises(RobotError, match="payload mass must be zero or positive and finite, got nan"):
        attach_payload(robot, Payload(float("nan")))
    with pytest.raises(RobotError, match="3 or 6 values"):
        attach_payload(robot, Payload(1.0, inertia=(1.0, 2.0)))  # type: ignore[arg-type]
    with pytest.raises(ScenarioError, match="cannot read scenario"):
        read_toml(EXAMPLES / "missing.toml")
