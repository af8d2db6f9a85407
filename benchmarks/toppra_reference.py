"""toppra, the independent reference the retiming is held against and timed against (a test and benchmark
dependency only; benchmarks/retime.py times it, tests/retime/ compare durations with it).

The path handed to toppra has the robot's coordinates and, appended, the two
wheel angles, so that toppra's own ``JointVelocityConstraint`` bounds the
wheel rates (theta_s, from Eq. (2) written out here) beside the arm joints'
speeds. Efforts and the lateral force come from toppra's generic
``SecondOrderConstraint`` with an inverse-dynamics callable that returns the
m actuator efforts and lambda of Eq. (14) for one state (the constraint
layer's solve), so the number of constrained quantities differs from the
path's dimension. toppra evaluates it itself, three states per grid point,
and discretises by interpolation, as mobman does.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import toppra
from toppra.constraint import (
    DiscretizationType,
    JointTorqueConstraint,
    JointVelocityConstraint,
    SecondOrderConstraint,
)
from toppra.interpolator import AbstractGeometricPath

from constraints import JointActuation, RollingWheelConstraint, inverse_dynamics
from mobman.dynamics.inverse import paper_formulation, wheels_have_inertia
from mobman.retime import GeometricPath, urdf_limits
from mobman.robot.robot import Robot

UNBOUNDED = 1e9
"""Speed bound [m/s, rad/s] given to toppra for the platform coordinates, which have none."""


class ScenarioPath(AbstractGeometricPath):
    """q(s) of a mobman path plus the wheel angles (rates and their s-derivatives written out here)."""

    def __init__(self, robot: Robot, path: GeometricPath) -> None:
        self.robot, self.path = robot, path
        self.n = 3 + len(robot.arm_joints)

    def __call__(self, s, order: int = 0):
        ss = np.atleast_1d(np.asarray(s, dtype=float))
        m = self.path.sample(ss)
        r, b = self.robot.wheels[0].radius, self.robot.track
        phi = m.q[:, 2]
        c, si = np.cos(phi), np.sin(phi)
        xs, ys, ps = m.q_dot[:, 0], m.q_dot[:, 1], m.q_dot[:, 2]
        forward = c * xs + si * ys
        rate = np.stack([(forward - b / 2 * ps) / r, (forward + b / 2 * ps) / r], -1)
        if order == 0:
            step = np.diff(ss)[:, None]
            angle = np.vstack([np.zeros((1, 2)), np.cumsum(0.5 * (rate[1:] + rate[:-1]) * step, 0)])
            out = np.hstack([m.q, angle])
        elif order == 1:
            out = np.hstack([m.q_dot, rate])
        else:
            xss, yss, pss = m.q_ddot[:, 0], m.q_ddot[:, 1], m.q_ddot[:, 2]
            fwd = c * xss + si * yss + ps * (-si * xs + c * ys)
            out = np.hstack([m.q_ddot, np.stack([(fwd - b / 2 * pss) / r, (fwd + b / 2 * pss) / r], -1)])
        return out[0] if np.ndim(s) == 0 else out

    @property
    def dof(self) -> int:
        return self.n + 2

    @property
    def path_interval(self):
        return np.array([0.0, self.path.length])


def inverse_dynamics_callable(robot: Robot, n: int):
    """(q, q_dot, q_ddot) of the augmented path -> [tau_1..tau_m, lambda] for one state."""
    if not wheels_have_inertia(robot):
        constraint, actuation = paper_formulation(robot)

        def one(q, v, a):
            sol = inverse_dynamics(robot.reduced_model, constraint, actuation, q[None, :n], v[None, :n], a[None, :n])
            return np.append(sol.tau[0], sol.lam[0, 0])

        return one
    wheels = RollingWheelConstraint(robot.model, robot.wheels)
    joints = JointActuation(robot.model, robot.actuators)

    def one_b(q, v, a):
        qf, vf, af = robot.full_state(q[None, :n], v[None, :n], a[None, :n], q[None, n:], v[None, n:], a[None, n:])
        sol = inverse_dynamics(robot.model, wheels, joints, qf, vf, af)
        normal = np.array([-np.sin(q[2]), np.cos(q[2])])
        lateral = -sum(sol.lam[0, 2 * i : 2 * i + 2] @ normal for i in range(len(robot.wheels)))
        return np.append(sol.tau[0], lateral)

    return one_b


def effort_constraints(
    robot: Robot, path: GeometricPath, margin: float = 1.0, lateral_force: float | None = None
) -> tuple[ScenarioPath, list]:
    """toppra's path and constraints for mobman's effort, lateral-force and speed limits (:func:`urdf_limits`)."""
    limits = urdf_limits(robot, margin, lateral_force)
    geo = ScenarioPath(robot, path)
    bounds = limits.bounds
    rows = np.flatnonzero(np.isfinite(bounds))
    select = np.eye(len(bounds))[rows]
    f = np.vstack([select, -select])
    g = np.concatenate([bounds[rows], bounds[rows]])
    dynamics = SecondOrderConstraint(
        inverse_dynamics_callable(robot, geo.n),
        lambda q: f,
        lambda q: g,
        geo.dof,
        discretization_scheme=DiscretizationType.Interpolation,
    )
    return geo, [_speeds(geo, limits), dynamics]


def _speeds(geo: ScenarioPath, limits) -> JointVelocityConstraint:  # type: ignore[no-untyped-def]
    """The arm joints' and the wheels' speed limits on the augmented path (none on the platform coordinates)."""
    vmax = np.full(geo.dof, UNBOUNDED)
    vmax[3 : geo.n] = np.minimum(limits.velocity[2:], UNBOUNDED)
    vmax[geo.n :] = np.minimum(limits.velocity[:2], UNBOUNDED)
    return JointVelocityConstraint(np.stack([-vmax, vmax], -1))


def parameterise(constraints: list, geo: AbstractGeometricPath, s: np.ndarray) -> np.ndarray:
    """s' at the grid points ``s``, rest to rest, by toppra's Seidel solver."""
    algo = toppra.algorithm.TOPPRA(constraints, geo, gridpoints=s, solver_wrapper="seidel")
    _, sd, _, _ = algo.compute_parameterization(0.0, 0.0, return_data=True)
    if sd is None:
        raise RuntimeError("toppra found the path infeasible")
    return sd


def duration(s: np.ndarray, sd: np.ndarray) -> float:
    """The time [s] to run the grid ``s`` at the speeds s' ``sd`` (the trapezoidal rule on 1 / s')."""
    return float(np.sum(2.0 * np.diff(s) / (sd[:-1] + sd[1:])))


def toppra_retime(
    robot: Robot, path: GeometricPath, s: np.ndarray, margin: float = 1.0, lateral_force: float | None = None
) -> tuple[float, np.ndarray]:
    """toppra's duration [s] and s' at the grid points ``s`` [s], rest to rest."""
    geo, constraints = effort_constraints(robot, path, margin, lateral_force)
    sd = parameterise(constraints, geo, s)
    return duration(s, sd), sd


class ArmPath(AbstractGeometricPath):
    """The arm coordinates of a mobman path alone (for a platform held still: a fixed-base arm)."""

    def __init__(self, path: GeometricPath, n_arm: int) -> None:
        self.path, self.n_arm = path, n_arm

    def __call__(self, s, order: int = 0):
        m = self.path.sample(np.atleast_1d(np.asarray(s, dtype=float)))
        out = (m.q, m.q_dot, m.q_ddot)[order][:, 3:]
        return out[0] if np.ndim(s) == 0 else out

    @property
    def dof(self) -> int:
        return self.n_arm

    @property
    def path_interval(self):
        return np.array([0.0, self.path.length])


def toppra_fixed_base(
    arm: pin.Model, path: GeometricPath, effort: np.ndarray, velocity: np.ndarray, s: np.ndarray
) -> float:
    """toppra's duration [s] on the grid ``s`` for a fixed-base Pinocchio arm: its own torque constraint on RNEA."""
    data = arm.createData()
    torque = JointTorqueConstraint(
        lambda q, v, a: pin.rnea(arm, data, q, v, a),
        np.stack([-effort, effort], -1),
        np.zeros(arm.nv),
        discretization_scheme=DiscretizationType.Interpolation,
    )
    speeds = JointVelocityConstraint(np.stack([-velocity, velocity], -1))
    return duration(s, parameterise([speeds, torque], ArmPath(path, arm.nv), s))


def _ground_quantities(robot: Robot, n: int):
    """(q, q_dot, q_ddot) of the augmented path -> [tau, lambda, F_ground, N_ground, wheel spin torques].

    The ground wrench is the rate of the centroidal momentum minus m g (Pinocchio on the full model, wheels
    spinning); the spin torques are RNEA's at the wheel joints: written here, independently of mobman.retime.
    """
    efforts = inverse_dynamics_callable(robot, n)
    model = robot.model
    data = model.createData()
    mass = float(pin.computeTotalMass(model))
    gravity = np.asarray(model.gravity.linear)
    idx = [model.joints[model.getJointId(w.joint)].idx_v for w in robot.wheels]

    def one(q, v, a):
        qf, vf, af = robot.full_state(q[None, :n], v[None, :n], a[None, :n], q[None, n:], v[None, n:], a[None, n:])
        dh = pin.computeCentroidalMomentumTimeVariation(model, data, qf[0], vf[0], af[0]).vector
        spin = pin.rnea(model, data, qf[0], vf[0], af[0])[idx] if wheels_have_inertia(robot) else np.zeros(2)
        return np.concatenate([efforts(q, v, a), dh[:3] - mass * gravity, dh[3:], spin])

    return one


def toppra_retime_ground(
    robot: Robot, path: GeometricPath, s: np.ndarray, ground_matrix: np.ndarray, margin: float = 1.0
) -> float:
    """toppra's duration [s] on the grid ``s`` with the effort and speed limits and the ground rows G y <= 0.

    ``ground_matrix`` (N, R, 11): mobman's rows at the grid points, over y = [F (3), N (3), tau_l, tau_r,
    spin_l, spin_r, lambda] (mobman.retime.ground); they are re-indexed onto the quantities toppra's callable
    computes itself and handed over as the rows of a generic SecondOrderConstraint, picked by the grid point
    whose configuration is nearest to toppra's q.
    """
    limits = urdf_limits(robot, margin)
    geo = ScenarioPath(robot, path)
    m = len(limits.names)
    bounds = limits.bounds
    rows = np.flatnonzero(np.isfinite(bounds))
    select = np.eye(m + 1 + 8)[rows]
    column = np.array([m + 1, m + 2, m + 3, m + 4, m + 5, m + 6, 0, 1, m + 7, m + 8, m])  # y -> toppra's order
    grid_q = path.sample(s).q

    def matrix(q):
        i = int(np.argmin(np.sum((grid_q - q[: geo.n]) ** 2, axis=1)))
        g = np.zeros((ground_matrix.shape[1], m + 1 + 8))
        g[:, column] = ground_matrix[i]
        return np.vstack([select, -select, g])

    offsets = np.concatenate([bounds[rows], bounds[rows], np.zeros(ground_matrix.shape[1])])
    dynamics = SecondOrderConstraint(
        _ground_quantities(robot, geo.n), matrix, lambda q: offsets, geo.dof,
        discretization_scheme=DiscretizationType.Interpolation,
    )  # fmt: skip
    return duration(s, parameterise([_speeds(geo, limits), dynamics], geo, s))
