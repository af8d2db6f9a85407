"""The skid-steer model (Kozlowski and Pazderski, 2004) against energy and statics, not against itself.

- Steady straight drive: each side pushes half the rolling resistance, f_r m g r / 2.
- Power balance: the motors' power equals the rate of change of the kinetic energy
  (1/2 m (v_x^2 + v_y^2) + 1/2 I omega^2, by central differences) plus the power friction dissipates,
  along time-varying turning motions and in steady turns.
- Straight acceleration: the side torques add up to r (m a + f_r m g).
"""

from __future__ import annotations

import numpy as np
import pytest

from mobman.dynamics.skid_steer import GRAVITY, SkidSteerBase, skid_steer_torques
from mobman.errors import DynamicsError

WHEELS = ((0.25, 0.22), (0.25, -0.22), (-0.2, 0.22), (-0.2, -0.22))  # (x, y) from the centre of mass [m]
MASS, INERTIA, RADIUS = 40.0, 2.2, 0.08
TOL = 1e-9  # relative
POWER_RTOL = 1e-7  # relative to the largest power: central differences of the kinetic energy, h = 1e-5 s


def base(x_icr: float = 0.0) -> SkidSteerBase:
    loads = SkidSteerBase.static_loads(MASS, WHEELS)
    return SkidSteerBase(MASS, INERTIA, RADIUS, WHEELS, loads, rolling_resistance=0.03, lateral_friction=0.6,
                         x_icr=x_icr)  # fmt: skip


def test_static_loads_carry_the_weight_about_the_centre_of_mass():
    loads = np.array(SkidSteerBase.static_loads(MASS, WHEELS))
    assert loads.sum() == pytest.approx(MASS * GRAVITY, rel=TOL)
    assert np.dot(loads, [x for x, _ in WHEELS]) == pytest.approx(0.0, abs=TOL * MASS * GRAVITY)


def test_a_steady_straight_drive_pushes_half_the_rolling_resistance_on_each_side():
    sol = skid_steer_torques(base(), [0.5], [0.0], [0.0], [0.0])
    expected = 0.03 * MASS * GRAVITY * RADIUS / 2
    assert sol.tau_left[0] == pytest.approx(expected, rel=TOL)
    assert sol.tau_right[0] == pytest.approx(expected, rel=TOL)
    assert abs(sol.lateral_force[0]) < 1e-9


def test_straight_acceleration_adds_the_inertial_force():
    sol = skid_steer_torques(base(), [0.5], [0.0], [0.8], [0.0])
    total = sol.tau_left[0] + sol.tau_right[0]
    assert total == pytest.approx(RADIUS * (MASS * 0.8 + 0.03 * MASS * GRAVITY), rel=TOL)


@pytest.mark.parametrize("x_icr", [0.0, 0.05, -0.1])
def test_power_balance_along_turning_motions(x_icr):
    b = base(x_icr)
    t = np.linspace(0.0, 3.0, 61)
    h = 1e-5

    def twist(tt):
        return 0.4 + 0.3 * np.sin(tt), 0.8 * np.cos(1.3 * tt) - 0.2  # v_x [m/s], omega [rad/s]

    def kinetic(tt):
        vx, w = twist(tt)
        return 0.5 * MASS * (vx**2 + (x_icr * w) ** 2) + 0.5 * INERTIA * w**2

    vx, w = twist(t)
    vxd, wd = 0.3 * np.cos(t), -0.8 * 1.3 * np.sin(1.3 * t)
    sol = skid_steer_torques(b, vx, w, vxd, wd)
    power = sol.tau_left * sol.theta_dot_left + sol.tau_right * sol.theta_dot_right
    d_kinetic = (kinetic(t + h) - kinetic(t - h)) / (2 * h)
    np.testing.assert_allclose(power, d_kinetic + sol.dissipated, atol=POWER_RTOL * np.max(np.abs(power)), rtol=0)
    assert np.all(sol.dissipated >= 0)  # friction only takes energy


def test_a_steady_turn_needs_more_torque_on_the_outer_side_and_dissipates_what_the_motors_give():
    sol = skid_steer_torques(base(), [0.5], [0.6], [0.0], [0.0])  # a left turn: the right side is outside
    assert sol.tau_right[0] > sol.tau_left[0]
    power = sol.tau_left[0] * sol.theta_dot_left[0] + sol.tau_right[0] * sol.theta_dot_right[0]
    assert power == pytest.approx(sol.dissipated[0], rel=1e-9)
    assert sol.theta_dot_right[0] == pytest.approx((0.5 + 0.22 * 0.6) / RADIUS, rel=TOL)


@pytest.mark.parametrize(
    ("change", "message"),
    [({"x_icr": 0.3}, "x_icr = 0.3 m must lie within the wheelbase"), ({"mass": -1.0}, "mass must be positive"),
     ({"wheels": ((0.2, 0.1), (-0.2, 0.1))}, "wheels on both sides")],  # fmt: skip
)
def test_a_base_that_cannot_be_is_refused(change, message):
    args = {"mass": MASS, "yaw_inertia": INERTIA, "radius": RADIUS, "wheels": WHEELS, "loads": (1.0,) * 4,
            "rolling_resistance": 0.03, "lateral_friction": 0.6} | change  # fmt: skip
    if len(args["wheels"]) != len(args["loads"]):
        args["loads"] = (1.0,) * len(args["wheels"])
    with pytest.raises(DynamicsError, match=message):
        SkidSteerBase(**args)
