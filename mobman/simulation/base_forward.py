"""Forward simulation of every ideal base (mecanum, steered, caster): the full model on the constraint manifold.

The full model (wheel spins, steering joints and caster swivels free, each with its inertia) moves with
v = S(q) nu, A(q) S(q) = 0, the rows A(q) of every wheel (:class:`constraints.RollingWheelConstraint`: Eq. (11)
assembled per wheel, Campion et al., 1996), and its accelerations solve the projected Eq. (14),

    S^T M S w = S^T (E tau - V - M a_p),   a = S w + a_p,  A a_p = -A_dot v,

(:func:`constraints.reduced_forward_dynamics`: the same equation as S^T M S nu' = S^T (E tau - V - M S_dot nu)
without S_dot). Any number of motors drives it: redundant ones (four mecanum wheels, twelve caster motors for
five free motions) add their efforts through E, and internal torques (the null space of S^T E) move nothing.

The velocities are split in three. Dependent ones (``D``: every wheel's spin and every off-centred caster's
swivel) follow from the others through the wheel rows, v_D = -A_D^+ A_K v_K (A_D has full column rank: a spin
sets its wheel's rolling row, a swivel with trail d its caster's sideways row). Kept ones (``K``: the platform's
x_dot, y_dot, phi_dot in the world frame, the steered wheels' steering rates) are states of their own, and the
arm's actuators' rates (their followers through Eq. (T1)). Steered wheels constrain the kept ones: the rows
C = (I - A_D A_D^+) A_K (the steered and fixed wheels' sideways rows) must vanish, and their null space has the
base's free motions as its dimension (:attr:`mobman.robot.bases.Base.freedoms`: one platform freedom and every
steering rate for a PR2-like base or a car, Campion's delta_m = 1) only where the steering angles agree on one
instantaneous centre of rotation. The simulator keeps the null space of that dimension: the right singular
vectors of C for its ``freedoms`` smallest singular values, as the projector P = T T^T (independent of the
basis chosen, so smooth in q); the kept velocities are P xi, xi the integrated state. On a mecanum or caster
base C = 0 and P = I (nu = the platform's velocity). Where integration errors or efforts that are not the
planned ones (a replay's interpolated efforts) leave the steering angles slightly disagreeing, the motion is the
nearest one the rows allow and their residual |A v| is reported (the no-slip residual of the simulation):
an ideal rolling model has no motion at all there.

Positions: every joint is R or SO(2), so q = ``pin.integrate(q0, delta)`` with delta the integrated v
(:func:`mobman.simulation.forward.check_commutative`), as in :mod:`mobman.simulation.forward`; steering and
caster swivel angles are states like the wheel angles. Skid-steer bases are refused (:func:`require_ideal`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import ConstraintError, CoupledActuation, RollingWheelConstraint
from mobman.errors import SimulationError
from mobman.motion import check_times
from mobman.robot.pinocchio_model import dissipative_efforts
from mobman.robot.robot import Robot
from mobman.simulation.forward import (
    Efforts,
    Feedback,
    Simulation,
    SimulationOptions,
    TorqueInput,
    check_commutative,
    effort_limits,
    integrate,
    integrator,
    samples,
)

Arr = NDArray[np.float64]
SKID_REFUSAL = (
    "simulate does not support skid_steer bases: their wheels slide sideways to turn, so the rolling constraint "
    "the simulator integrates does not hold, and the sliding model's Coulomb lateral friction (Kozlowski and "
    "Pazderski) would need a regularised, stiff integration that mobman does not have"
)


def require_ideal(robot: Robot, what: str = "simulate") -> None:
    """Refuse a skid-steer base with one line (:data:`SKID_REFUSAL`, naming ``what``)."""
    if robot.base_kind == "skid_steer":
        raise SimulationError(SKID_REFUSAL.replace("simulate", what, 1))


def _v_index(robot: Robot, name: str) -> int:
    model = robot.model
    return int(model.joints[model.getJointId(name)].idx_v)


class BaseDynamics(Efforts):
    """The right-hand side of a base's forward dynamics and what follows from a state y = [delta, xi, nu_arm].

    delta (nv,): the integrated velocity; xi: the kept velocities (module docstring: platform, then steering
    rates of steered wheels); nu_arm: the arm actuators' rates.
    """

    def __init__(self, robot: Robot, q_start: Arr, angles0: Arr, arm0: Arr, torque: TorqueInput,
                 feedback: Feedback | None, options: SimulationOptions) -> None:  # fmt: skip
        if robot.base is None:
            raise SimulationError(f"{robot.name} has no base description")
        require_ideal(robot)
        model = robot.model
        self.robot, self.model, self.data = robot, model, model.createData()
        self.constraint = RollingWheelConstraint(model, list(robot.wheels))
        base = robot.base
        kept_steering = [w.steering for w in base.wheels if w.role == "steered" and w.steering is not None]
        kept_steering = list(dict.fromkeys(kept_steering))
        swivels = list(dict.fromkeys(w.steering for w in base.wheels if w.role == "caster" and w.steering))
        root = _v_index(robot, "root_joint")
        self.kept = np.array([root, root + 1, root + 2, *(_v_index(robot, n) for n in kept_steering)])
        self.dependent = np.array([_v_index(robot, n) for n in (*base.wheel_joints, *swivels)])
        self.freedoms = int(base.freedoms)
        if not 0 < self.freedoms <= len(self.kept):
            raise SimulationError(f"the {base.kind} base has {self.freedoms} free motions for {len(self.kept)} kept "
                                  "velocities: it cannot be simulated")  # fmt: skip
        coupling = robot.coupling_matrix()
        n_motors = len(robot.base_actuators)
        joints = (*robot.base_actuators, *robot.driven_joints)
        self.e = CoupledActuation(model, joints, robot.actuators, coupling).matrix(np.zeros(model.nq))
        self.driven_v = np.array([_v_index(robot, n) for n in robot.driven_joints], dtype=int)
        self.arm_coupling = coupling[n_motors:, n_motors:]  # driven joints' rates from the arm actuators'
        self.arm_act_v = np.array([_v_index(robot, n) for n in robot.arm_joints], dtype=int)
        self.joint_v = np.array([_v_index(robot, n) for n in joints], dtype=int)
        self.base_v = np.array([_v_index(robot, n) for n in robot.base_joints], dtype=int)
        self.motor_v = np.array([_v_index(robot, n) for n in robot.base_actuators], dtype=int)
        self.motor_cols = np.array([robot.base_joints.index(n) for n in robot.base_actuators], dtype=int)
        self.damping, self.friction = robot.dissipation()
        self.limits = effort_limits(robot)
        self.q_start, self.angles0, self.arm0 = q_start, angles0, arm0
        self.torque, self.feedback, self.options = torque, feedback, options
        self.n = len(robot.actuators)
        self.n_kept = len(self.kept)
        self.rank = model.nv - self.freedoms - len(self.driven_v)

    def basis(self, q: Arr, mat: Arr) -> tuple[Arr, Arr]:
        """(S, P): the null-space basis (nv, freedoms + n_arm) at ``q`` (rows ``mat`` = A(q)) and the kept
        velocities' projector P."""
        a_d, a_k = mat[:, self.dependent], mat[:, self.kept]
        pinv_d = np.linalg.pinv(a_d)
        c = a_k - a_d @ (pinv_d @ a_k)  # the rows left on the kept velocities (module docstring)
        vt = np.linalg.svd(c, full_matrices=True)[2]
        t = vt[len(self.kept) - self.freedoms :].T  # the smallest `freedoms` singular directions
        nv = self.model.nv
        n_arm = self.arm_coupling.shape[1]
        s = np.zeros((nv, self.freedoms + n_arm))
        s[self.kept, : self.freedoms] = t
        s[self.dependent, : self.freedoms] = -pinv_d @ (a_k @ t)
        if n_arm:
            arm = np.zeros((nv, n_arm))
            arm[self.driven_v] = self.arm_coupling
            arm[self.dependent] -= pinv_d @ (mat @ arm)  # zero unless a wheel hangs below a driven joint
            s[:, self.freedoms :] = arm
        return s, t @ t.T

    def velocity(self, q: Arr, mat: Arr, xi: Arr, nu_arm: Arr) -> tuple[Arr, Arr]:
        """(v, S): the full velocity of the kept state (projected: T T^T xi) and the arm's rates, and the basis."""
        s, _ = self.basis(q, mat)
        coords = np.concatenate([s[self.kept, : self.freedoms].T @ xi, nu_arm])
        return s @ coords, s

    def accelerations(self, q: Arr, v: Arr, s: Arr, mat: Arr, force: Arr) -> Arr:
        """a = S w + a_p with S^T M S w = S^T (force - V - M a_p) (module docstring).

        a_p = -A^+ A_dot v with the pseudo-inverse of A(q) cut at the rank the base has on its constraint
        manifold (nv less the free motions): where the steering angles disagree by epsilon, A's extra singular
        value epsilon would put 1 / epsilon into a_p (a stiff, wrong motion) instead of dropping that row.
        """
        model, data = self.model, self.data
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        bias = pin.rnea(model, data, q, v, np.zeros(model.nv))
        drift = self.constraint.drift(q, v)
        u, sv, vt = np.linalg.svd(mat, full_matrices=False)
        r = min(self.rank, len(sv))
        a_p = -vt[:r].T @ ((u[:, :r].T @ drift) / sv[:r])
        try:
            w = np.linalg.solve(s.T @ m @ s, s.T @ (force - bias - m @ a_p))
        except np.linalg.LinAlgError as exc:
            raise ConstraintError("the reduced mass matrix S^T M S is singular: a free motion has no inertia") from exc
        return np.asarray(s @ w + a_p, dtype=float)

    def evaluate(self, time: float, y: Arr) -> tuple[Arr, Arr, Arr, Arr, tuple[Arr, Arr, Arr]]:
        """q, v, a, actuator positions (base motors, then arm) and the efforts at state y."""
        nv = self.model.nv
        q = pin.integrate(self.model, self.q_start, y[:nv])
        mat = self.constraint.matrix(q)
        v, s = self.velocity(q, mat, y[nv : nv + self.n_kept], y[nv + self.n_kept :])
        base_angles = self.angles0 + y[self.base_v]
        positions = np.concatenate([base_angles[self.motor_cols], self.arm0 + y[self.arm_act_v]])
        rates = np.concatenate([v[self.motor_v], v[self.arm_act_v]])
        efforts = self.efforts(time, positions, rates)
        force = self.e @ efforts[0]
        force[self.joint_v] -= dissipative_efforts(self.damping, self.friction, v[self.joint_v])
        a = self.accelerations(q, v, s, mat, force)
        return q, v, a, positions, efforts


def simulate_base(
    robot: Robot,
    torque: TorqueInput,
    t: Arr,
    q0: Arr,
    q_dot0: Arr,
    base_angle0: Arr,
    base_rate0: Arr,
    options: SimulationOptions = SimulationOptions(),  # noqa: B008 (frozen)
    feedback: Feedback | None = None,
) -> Simulation:
    """Integrate an ideal base's constrained dynamics (module docstring) from a state, sampled at ``t``.

    Args:
        torque: efforts tau(t), one per actuator of ``robot.actuators`` (base motors, then arm) [N m or N].
        q0, q_dot0: the motion's coordinates (x_F, y_F, phi, arm...) and their rates (3 + n_arm,) at t[0].
        base_angle0, base_rate0: the base's joints' angles and rates (``robot.base_joints``) at t[0] [rad, rad/s];
            the steered wheels' steering rates are used (wheel spins and caster swivels follow from the rows).

    Returns a :class:`Simulation` whose ``wheel_angle`` and ``wheel_rate`` hold every base joint (``base_joints``
    order) and whose ``positions`` are the actuators' (base motors' angles, then arm).
    """
    t = check_times(t)
    require_ideal(robot)
    check_commutative(robot.model)
    n_arm, k = len(robot.arm_joints), len(robot.base_joints)
    q0, q_dot0 = np.asarray(q0, dtype=float), np.asarray(q_dot0, dtype=float)
    angles0, rates0 = np.asarray(base_angle0, dtype=float), np.asarray(base_rate0, dtype=float)
    if q0.shape != (3 + n_arm,) or q_dot0.shape != (3 + n_arm,) or angles0.shape != (k,) or rates0.shape != (k,):
        raise SimulationError(
            f"initial state must be q0 and q_dot0 ({3 + n_arm},) and base angles and rates ({k},); got {q0.shape}, "
            f"{q_dot0.shape}, {angles0.shape} and {rates0.shape}"
        )
    if not all(np.all(np.isfinite(x)) for x in (q0, q_dot0, angles0, rates0)):
        raise SimulationError("initial state holds NaN or infinite values")
    zeros = np.zeros((1, len(q0)))
    q_start, v_start, _ = robot.full_state(q0[None], q_dot0[None], zeros, angles0[None], rates0[None],
                                           np.zeros((1, k)))  # fmt: skip
    dyn = BaseDynamics(robot, q_start[0], angles0, q0[3:], torque, feedback, options)
    model = robot.model
    xi0 = v_start[0][dyn.kept]
    nu_arm0 = q_dot0[3:] if n_arm else np.zeros(0)
    y0 = np.concatenate([np.zeros(model.nv), xi0, nu_arm0])
    rates = np.concatenate([dyn.kept, dyn.arm_act_v])  # the kept velocities and the arm's are states themselves
    ys, count = integrate(dyn, rates, t, y0, integrator(robot, options), options)
    return samples(dyn, ys, t, count, dyn.arm_act_v, dyn.base_v)
