"""The URDF of the paper's robot: current, physically valid, and true to Tables 1 and 2."""

from __future__ import annotations

import io

import numpy as np
import pytest
import yourdfpy

from mobman.robot.paper_description import DEFAULT_PATH, paper_urdf
from mobman.robot.paper_parameters import PAPER, PaperParameters

TOL = 1e-12


def _parsed(text: str) -> yourdfpy.URDF:
    return yourdfpy.URDF.load(io.StringIO(text), load_meshes=False, build_scene_graph=True)


def test_committed_urdf_is_current():
    assert DEFAULT_PATH.read_text(encoding="utf-8") == paper_urdf(), (
        "urdf/paper_robot.urdf is stale: run python -m mobman.robot.paper_description"
    )


def test_inertia_tensors_are_physically_valid():
    urdf = _parsed(DEFAULT_PATH.read_text(encoding="utf-8"))
    for link in urdf.robot.links:
        if link.inertial is None:
            continue
        inertia = link.inertial.inertia
        eig = np.linalg.eigvalsh(inertia)
        assert np.all(eig > 0), link.name
        assert eig[0] + eig[1] >= eig[2] - TOL, link.name
        assert link.inertial.mass > 0


def test_masses_and_vertical_inertias_are_table_2():
    urdf = _parsed(DEFAULT_PATH.read_text(encoding="utf-8"))
    links = {link.name: link for link in urdf.robot.links}
    for name, mass, izz in (("base_link", 50.0, 1.417), ("link_1", 4.0, 0.030), ("link_2", 3.5, 0.036)):
        assert links[name].inertial.mass == pytest.approx(mass, abs=TOL)
        assert links[name].inertial.inertia[2, 2] == pytest.approx(izz, abs=TOL)
    # Massless wheels, as in the paper.
    assert links["wheel_left_link"].inertial is None
    assert links["wheel_right_link"].inertial is None


def test_geometry_is_table_1():
    urdf = _parsed(DEFAULT_PATH.read_text(encoding="utf-8"))
    joints = {j.name: j for j in urdf.robot.joints}
    left = joints["wheel_left_joint"].origin[:3, 3]
    right = joints["wheel_right_joint"].origin[:3, 3]
    assert left[1] - right[1] == pytest.approx(0.6, abs=TOL)  # track b
    assert left[0] == pytest.approx(-0.5, abs=TOL)  # G is l_G behind F (base_link origin)
    assert left[2] == pytest.approx(0.2, abs=TOL)  # wheel centre at height r
    links = {link.name: link for link in urdf.robot.links}
    radius = links["wheel_left_link"].collisions[0].geometry.cylinder.radius
    assert radius == pytest.approx(0.2, abs=TOL)
    assert joints["joint_2"].origin[0, 3] == pytest.approx(0.5, abs=TOL)  # l_1
    assert joints["end_effector_joint"].origin[0, 3] == pytest.approx(0.5, abs=TOL)  # l_2
    assert links["link_1"].inertial.origin[0, 3] == pytest.approx(0.25, abs=TOL)  # l_11
    assert links["link_2"].inertial.origin[0, 3] == pytest.approx(0.25, abs=TOL)  # l_22
    assert links["base_link"].inertial.origin[0, 3] == pytest.approx(-0.5, abs=TOL)  # G on the axle


def test_every_link_has_a_visual():
    urdf = _parsed(DEFAULT_PATH.read_text(encoding="utf-8"))
    for link in urdf.robot.links:
        assert link.visuals, link.name


def test_wheel_mass_adds_a_valid_inertial():
    urdf = _parsed(paper_urdf(PaperParameters(wheel_mass=2.0)))
    wheel = {link.name: link for link in urdf.robot.links}["wheel_left_link"]
    assert wheel.inertial.mass == pytest.approx(2.0)
    assert wheel.inertial.inertia[1, 1] == pytest.approx(2.0 * 0.2**2 / 2)


def test_impossible_platform_inertia_is_refused():
    with pytest.raises(ValueError, match="J_0=100"):
        paper_urdf(PaperParameters(J_0=100.0))


def test_loaded_model_matches_parameters(robot):
    assert robot.reduced_model.nq == robot.reduced_model.nv == 5
    assert [robot.reduced_model.names[i] for i in range(1, 4)] == ["root_joint", "joint_1", "joint_2"]
    assert sum(i.mass for i in robot.model.inertias) == pytest.approx(PAPER.m_0 + PAPER.m_1 + PAPER.m_2)
