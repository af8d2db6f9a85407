"""The bases written by tests/support/base_urdfs.py are what their numbers say (checked in Pinocchio's model)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from tests.support import base_urdfs as bu

TOL = 1e-12  # [m]


def placements(text: str) -> dict[str, pin.SE3]:
    model = pin.buildModelFromXML(text)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    return {model.names[j]: data.oMi[j] for j in range(1, model.njoints)}


@pytest.mark.parametrize("build", [bu.mecanum_urdf, bu.skid_steer_urdf])
def test_four_wheel_bases_put_their_axles_along_y_at_the_corners(build):
    b = bu.Base(radius=0.07, wheelbase=0.6, track=0.5, x_offset=0.03)
    found = placements(build(b))
    for corner, centre in b.wheel_centres().items():
        placement = found[f"wheel_{corner}_joint"]
        np.testing.assert_allclose(placement.translation, centre, atol=TOL)
        axis = placement.rotation[:, 2] if build is bu.mecanum_urdf else placement.rotation[:, 1]
        np.testing.assert_allclose(axis, [0.0, 1.0, 0.0], atol=TOL)
    assert centre[2] == pytest.approx(0.07)  # on the ground


def test_pr2_like_casters_carry_two_wheels_either_side_of_their_axis_behind_it():
    b = bu.Base(wheelbase=0.45, track=0.45, radius=0.075, caster_offset=0.02, wheel_offset_y=0.05)
    found = placements(bu.caster_pr2_urdf(b))
    axis = found["fl_caster_rotation_joint"].translation
    np.testing.assert_allclose(axis, [0.225, 0.225, 0.075], atol=TOL)
    np.testing.assert_allclose(found["fl_caster_l_wheel_joint"].translation, [0.205, 0.275, 0.075], atol=TOL)
    np.testing.assert_allclose(found["fl_caster_r_wheel_joint"].translation, [0.205, 0.175, 0.075], atol=TOL)


def test_masses_add_up():
    b = bu.Base(body_mass=20.0, wheel_mass=1.5, caster_mass=2.5)
    arm = 5.0
    expected = {bu.skid_steer_urdf: 20 + 4 * 1.5 + arm, bu.caster_pr2_urdf: 20 + 10 + 4 * 2.5 + 8 * 1.5 + arm,
                bu.offset_caster_urdf: 20 + 2 * 1.5 + 2 * (2.5 + 1.5) + arm}  # fmt: skip
    for build, mass in expected.items():
        model = pin.buildModelFromXML(build(b))
        assert sum(inertia.mass for inertia in model.inertias) == pytest.approx(mass, rel=1e-12)


def test_the_bases_shipped_in_urdf_are_current():
    folder = Path(__file__).resolve().parents[2] / "urdf"
    for name, build in bu.SHIPPED.items():
        assert (folder / name).read_text() == build(), f"urdf/{name} is stale: run python -m tests.support.base_urdfs"
