"""The generic constraint layer, on models it was not written for (built here with Pinocchio, no mobman)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from constraints import (
    Actuation,
    ConstraintError,
    HeadingFrame,
    JointActuation,
    ModelError,
    PlanarRollingConstraint,
    RollingWheelConstraint,
    ShapeError,
    StackedConstraint,
    Wheel,
    WheelGeometry,
    batched_rnea,
    inverse_dynamics,
    kkt_forward_dynamics,
    matrix_rank,
    orthogonal_complement,
    rank_threshold,
    reduced_forward_dynamics,
    solve_constrained,
)
from constraints.inverse import POOL_MIN_STATES
from constraints.planar_wheels import planar_root_joint

TOL = 1e-12
AGREE_RTOL = 1e-12  # geometric and Jacobian rows, relative to the largest magnitude compared
FIT_TOL = 1e-10  # |E tau - A^T lambda - h| [N, N m] of an exactly solvable Eq. (14)
NEWTON_TOL = 1e-9  # [N]
FD_STEP = 1e-6
FD_TOL = 1e-7
CART_RADIUS, CART_TRACK, CART_AXLE_X = 0.2, 0.6, -0.5  # [m]: the axle 0.5 m behind the root origin
CART_WHEELS = [Wheel("wheel_left", CART_RADIUS), Wheel("wheel_right", CART_RADIUS)]


def cart() -> pin.Model:
    """A differential-drive cart with a two-link arm, built by hand.

    The left wheel is a continuous joint about y; the right one, like TIAGo's, a continuous joint
    about z in a frame turned by -pi/2 about x (its axis is the body's +y as well). Both carry mass.
    """
    model = pin.Model()
    root = model.addJoint(0, planar_root_joint(), pin.SE3.Identity(), "root")
    model.appendBodyToJoint(
        root, pin.Inertia(20.0, np.array([-0.2, 0.05, 0.1]), np.diag([1.0, 2.0, 2.5])), pin.SE3.Identity()
    )
    left = pin.SE3(np.eye(3), np.array([CART_AXLE_X, CART_TRACK / 2, CART_RADIUS]))
    right = pin.SE3(pin.utils.rotate("x", -np.pi / 2), np.array([CART_AXLE_X, -CART_TRACK / 2, CART_RADIUS]))
    wheel_inertia = pin.Inertia(2.0, np.zeros(3), np.diag([0.02, 0.04, 0.02]))
    for name, placement, joint in (
        ("wheel_left", left, pin.JointModelRUBY()),
        ("wheel_right", right, pin.JointModelRUBZ()),
    ):
        jid = model.addJoint(root, joint, placement, name)
        inertia = wheel_inertia if name == "wheel_left" else pin.Inertia(2.0, np.zeros(3), np.diag([0.02, 0.02, 0.04]))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
    shoulder = model.addJoint(root, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.3])), "shoulder")
    model.appendBodyToJoint(
        shoulder, pin.Inertia(3.0, np.array([0.3, 0.0, 0.0]), np.diag([0.01, 0.1, 0.1])), pin.SE3.Identity()
    )
    elbow = model.addJoint(shoulder, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.6, 0.0, 0.0])), "elbow")
    model.appendBodyToJoint(
        elbow, pin.Inertia(1.5, np.array([0.25, 0.0, 0.0]), np.diag([0.01, 0.05, 0.05])), pin.SE3.Identity()
    )
    return model


def random_state(model: pin.Model, rng: np.random.Generator, n: int = 1):
    """Seeded configurations on the model's manifold (pin.integrate from neutral), velocities, accelerations."""
    q = np.array([pin.integrate(model, pin.neutral(model), rng.uniform(-3, 3, model.nv)) for _ in range(n)])
    return q, rng.uniform(-2, 2, (n, model.nv)), rng.uniform(-5, 5, (n, model.nv))


def unicycle(radius: float = 0.3) -> pin.Model:
    """A planar root carrying one wheel (axle along the body y) with mass: built here, by hand."""
    model = pin.Model()
    root = model.addJoint(0, planar_root_joint(), pin.SE3.Identity(), "root")
    model.appendBodyToJoint(
        root, pin.Inertia(10.0, np.array([0.1, 0.0, 0.0]), np.diag([1.0, 1.0, 1.5])), pin.SE3.Identity()
    )
    placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, radius]))
    wheel = model.addJoint(root, pin.JointModelRUBY(), placement, "wheel")
    model.appendBodyToJoint(wheel, pin.Inertia(1.0, np.zeros(3), np.diag([0.03, 0.05, 0.03])), pin.SE3.Identity())
    return model


def test_unicycle_rows_are_the_textbook_constraints(rng):
    radius = 0.3
    model = unicycle(radius)
    c = RollingWheelConstraint(model, [Wheel("wheel", radius)])
    for q in random_state(model, rng, 20)[0]:
        phi = q[2]
        # x_dot = r cos(phi) w, y_dot = r sin(phi) w: A = [[1, 0, 0, -r c], [0, 1, 0, -r s]].
        expected = np.array([[1.0, 0.0, 0.0, -radius * np.cos(phi)], [0.0, 1.0, 0.0, -radius * np.sin(phi)]])
        np.testing.assert_allclose(c.matrix(q), expected, atol=TOL)


@pytest.mark.parametrize("kind", ["jacobian", "geometric"])
def test_wheel_drift_is_time_derivative_of_matrix(kind, rng):
    model = cart()
    jacobian = RollingWheelConstraint(model, CART_WHEELS)
    c = jacobian if kind == "jacobian" else PlanarRollingConstraint.from_model(model, "root", CART_WHEELS)
    qs, vs, _ = random_state(model, rng, 10)
    for q, v in zip(qs, vs):
        ap = c.matrix(pin.integrate(model, q, v * FD_STEP))
        am = c.matrix(pin.integrate(model, q, -v * FD_STEP))
        np.testing.assert_allclose(c.drift(q, v), (ap - am) @ v / (2 * FD_STEP), atol=FD_TOL)


def test_two_wheels_on_one_axle_are_rank_deficient():
    model = cart()
    c = RollingWheelConstraint(model, CART_WHEELS)
    q = pin.neutral(model)
    a = c.matrix(q)
    assert a.shape == (4, model.nv)
    assert matrix_rank(a) == 3
    s = c.null_space(q)
    assert s.shape == (model.nv, 4)
    np.testing.assert_allclose(a @ s, 0, atol=TOL)
    np.testing.assert_allclose(s.T @ s, np.eye(4), atol=TOL)


def test_orthogonal_complement_of_redundant_rows(rng):
    base = rng.normal(size=(2, 6))
    a = np.vstack([base, base[0] * 2.0, base.sum(axis=0)])  # rank 2 with 4 rows
    s = orthogonal_complement(a)
    assert s.shape == (6, 4)
    np.testing.assert_allclose(a @ s, 0, atol=1e-12)
    np.testing.assert_allclose(s.T @ s, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(orthogonal_complement(np.zeros((0, 3))), np.eye(3))


def test_orthogonal_complement_rejects_bad_input():
    with pytest.raises(ShapeError, match="2-D"):
        orthogonal_complement(np.zeros(3))
    with pytest.raises(ShapeError, match="NaN"):
        orthogonal_complement(np.array([[np.nan, 1.0]]))


def test_unicycle_inverse_dynamics_matches_newton(rng):
    """Driving straight along the heading with acceleration u_dot: tau = (m_total + I_w / r^2) r u_dot."""
    radius = 0.3
    model = unicycle(radius)
    c = RollingWheelConstraint(model, [Wheel("wheel", radius)])
    act = JointActuation(model, ["wheel"])
    phi = 0.7
    u, u_dot = 1.2, 0.8
    q = np.array([0.0, 0.0, phi, 1.0, 0.0])
    v = np.array([u * np.cos(phi), u * np.sin(phi), 0.0, u / radius])
    a = np.array([u_dot * np.cos(phi), u_dot * np.sin(phi), 0.0, u_dot / radius])
    sol = inverse_dynamics(model, c, act, q[None], v[None], a[None])
    expected = (11.0 + 0.05 / radius**2) * radius * u_dot
    assert sol.tau[0, 0] == pytest.approx(expected, rel=1e-12)
    assert sol.constraint_residual[0] < 1e-14
    assert sol.fit_residual[0] < 1e-12


def test_solve_constrained_square_system_is_exact(rng):
    nv, k = 5, 1
    a = rng.normal(size=(1, k, nv))
    e = rng.normal(size=(1, nv, nv - k))
    tau = rng.normal(size=(nv - k,))
    lam = rng.normal(size=(k,))
    h = e[0] @ tau - a[0].T @ lam
    s = orthogonal_complement(a[0])[None]
    t, lm, fit = solve_constrained(h[None], e, a, s)
    np.testing.assert_allclose(t[0], tau, atol=1e-10)
    np.testing.assert_allclose(lm[0], lam, atol=1e-10)
    assert fit[0] < 1e-10


def test_solve_constrained_redundant_rows_gives_minimum_norm(rng):
    nv = 4
    row = rng.normal(size=nv)
    a = np.vstack([row, row])[None]  # the same row twice
    e = rng.normal(size=(1, nv, 3))
    tau = rng.normal(size=3)
    h = e[0] @ tau - row * 2.0  # total multiplier 2 split over two equal rows
    t, lm, fit = solve_constrained(h[None], e, a, orthogonal_complement(a[0])[None])
    np.testing.assert_allclose(t[0], tau, atol=1e-10)
    np.testing.assert_allclose(lm[0], [1.0, 1.0], atol=1e-10)  # minimum norm splits evenly
    assert fit[0] < 1e-10


def test_fewer_actuators_than_freedoms_reports_fit_residual(rng):
    nv = 4
    a = rng.normal(size=(1, 1, nv))
    e = rng.normal(size=(1, nv, 2))  # 3 free directions, 2 actuators
    h = rng.normal(size=(1, nv))
    _, _, fit = solve_constrained(h, e, a, orthogonal_complement(a[0])[None])
    assert fit[0] > 1e-3


def test_singular_actuation_is_an_error():
    a = np.array([[[1.0, 0.0, 0.0]]])
    e = np.array([[[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]])  # nothing acts along y or z
    s = orthogonal_complement(a[0])[None]
    with pytest.raises(ConstraintError, match="singular"):
        solve_constrained(np.zeros((1, 3)), e, a, s)


def test_errors_name_the_problem():
    model = cart()
    with pytest.raises(ModelError, match="'nope'"):
        RollingWheelConstraint(model, [Wheel("nope", 0.2)])
    with pytest.raises(ModelError, match="radius -1"):
        RollingWheelConstraint(model, [Wheel("wheel_left", -1)])
    with pytest.raises(ModelError, match="'root' has 3 velocities"):
        JointActuation(model, ["root"])
    c = RollingWheelConstraint(model, CART_WHEELS)
    with pytest.raises(ShapeError, match="shape"):
        c.matrix(np.zeros(3))
    with pytest.raises(ShapeError, match="NaN"):
        c.residual(np.full(model.nq, np.nan), np.zeros(model.nv))
    act = JointActuation(model, ["wheel_left", "wheel_right", "shoulder", "elbow"])
    bad = np.zeros((2, model.nq))
    with pytest.raises(ShapeError, match="v must have shape"):
        inverse_dynamics(model, c, act, bad, np.zeros((3, model.nv)), np.zeros((2, model.nv)))
    with pytest.raises(ShapeError, match=r"do not fit the model \(nq=9, nv=7\)"):
        inverse_dynamics(
            model, RollingWheelConstraint(unicycle(), [Wheel("wheel", 0.3)]), act, bad, bad[:, :7], bad[:, :7]
        )
    with pytest.raises(ShapeError, match="at least one"):
        StackedConstraint([])


def test_stacked_constraint_stacks_rows():
    model = cart()
    left = RollingWheelConstraint(model, CART_WHEELS[:1])
    right = RollingWheelConstraint(model, CART_WHEELS[1:])
    both = RollingWheelConstraint(model, CART_WHEELS)
    stacked = StackedConstraint([left, right])
    q = pin.neutral(model)
    v = np.linspace(-1, 1, model.nv)
    np.testing.assert_allclose(stacked.matrix(q), both.matrix(q), atol=TOL)
    np.testing.assert_allclose(stacked.drift(q, v), both.drift(q, v), atol=TOL)
    assert stacked.size == 4


def test_batched_complements_match_single_ones_and_refuse_rank_changes(rng):
    from constraints import orthogonal_complements

    stack = rng.normal(size=(5, 2, 6))
    batched = orthogonal_complements(stack)
    for a, s in zip(stack, batched):
        np.testing.assert_allclose(a @ s, 0, atol=1e-12)
        single = orthogonal_complement(a)
        # Same subspace: the projectors agree.
        np.testing.assert_allclose(s @ s.T, single @ single.T, atol=1e-12)
    stack[2, 1] = stack[2, 0]
    with pytest.raises(ShapeError, match=r"ranks \[1, 2\]"):
        orthogonal_complements(stack)


def test_geometric_rows_equal_the_jacobian_rows(rng):
    """PlanarRollingConstraint (wheel geometry, all states at once) against RollingWheelConstraint (Jacobians)."""
    model = cart()
    jacobian = RollingWheelConstraint(model, CART_WHEELS)
    geometric = PlanarRollingConstraint.from_model(model, "root", CART_WHEELS)
    q, v, a = random_state(model, rng, 50)
    np.testing.assert_allclose(geometric.matrices(q), jacobian.matrices(q), atol=TOL, rtol=0)
    np.testing.assert_allclose(geometric.drifts(q, v), jacobian.drifts(q, v), atol=TOL, rtol=0)
    s = geometric.null_spaces(q)
    np.testing.assert_allclose(jacobian.matrices(q) @ s, 0, atol=TOL)
    np.testing.assert_allclose(np.swapaxes(s, 1, 2) @ s, np.broadcast_to(np.eye(s.shape[2]), (50, 4, 4)), atol=TOL)
    act = JointActuation(model, ["wheel_left", "wheel_right", "shoulder", "elbow"])
    ref, fast = inverse_dynamics(model, jacobian, act, q, v, a), inverse_dynamics(model, geometric, act, q, v, a)
    for name in ("tau", "lam", "constraint_residual"):
        x, y = getattr(fast, name), getattr(ref, name)
        np.testing.assert_allclose(x, y, atol=AGREE_RTOL * max(1.0, np.max(np.abs(y))), rtol=0, err_msg=name)
    # Eq. (14) holds exactly in both (the fit residuals are rounding, not to be compared with each other).
    assert max(np.max(fast.fit_residual), np.max(ref.fit_residual)) < FIT_TOL


def test_wheel_multipliers_are_minus_the_ground_forces(rng):
    """Newton for the whole cart: the ground forces -lambda (world x, y per wheel) sum to m a_com (horizontal)."""
    model = cart()
    data = model.createData()
    geometric = PlanarRollingConstraint.from_model(model, "root", CART_WHEELS)
    act = JointActuation(model, ["wheel_left", "wheel_right", "shoulder", "elbow"])
    q, v, a = random_state(model, rng, 20)
    # Project (v, a) onto the constraint: v feasible, a satisfying A a + drift = 0.
    for i in range(len(q)):
        s = geometric.null_space(q[i])
        v[i] = s @ (s.T @ v[i])
        amat = geometric.matrix(q[i])
        a[i] = s @ (s.T @ a[i]) - np.linalg.pinv(amat) @ geometric.drift(q[i], v[i])
    sol = inverse_dynamics(model, geometric, act, q, v, a)
    assert np.max(sol.constraint_residual) < TOL and np.max(sol.fit_residual) < FIT_TOL
    mass = sum(inertia.mass for inertia in model.inertias)
    for i in range(len(q)):
        pin.centerOfMass(model, data, q[i], v[i], a[i])
        ground = -(sol.lam[i, 0:2] + sol.lam[i, 2:4])
        np.testing.assert_allclose(ground, mass * data.acom[0][:2], atol=NEWTON_TOL, rtol=0)


def test_heading_frame_of_the_unicycle_is_its_textbook_row_in_body_velocities():
    """In (forward, leftward, phi_dot, w) the unicycle's rows are constant: [[1, 0, 0, -r], [0, 1, 0, 0]]."""
    radius = 0.3
    c = PlanarRollingConstraint.from_model(unicycle(radius), "root", [Wheel("wheel", radius)])
    np.testing.assert_allclose(c.heading_frame.matrix, [[1.0, 0.0, 0.0, -radius], [0.0, 1.0, 0.0, 0.0]], atol=TOL)
    assert c.size == 2 and c.heading_frame.heading == 2 and c.heading_frame.turn == 2


def test_geometric_rows_refuse_what_they_cannot_describe():
    model = cart()
    with pytest.raises(ModelError, match="root joint 'nope'"):
        PlanarRollingConstraint.from_model(model, "nope", CART_WHEELS)
    with pytest.raises(ModelError, match="'shoulder' has nq=1"):
        PlanarRollingConstraint.from_model(model, "shoulder", CART_WHEELS)
    with pytest.raises(ModelError, match="'elbow' must be a 1-DoF joint mounted on the root"):
        PlanarRollingConstraint.from_model(model, "root", [Wheel("elbow", 0.2)])
    with pytest.raises(ModelError, match="wheel joint 'nope'"):
        PlanarRollingConstraint.from_model(model, "root", [Wheel("nope", 0.2)])
    body_frame = pin.Model()  # a planar root with body-frame velocities (and nq = 4) is not supported
    body_frame.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "root")
    with pytest.raises(ModelError, match="nq=4, nv=3"):
        PlanarRollingConstraint.from_model(body_frame, "root", [])
    shifted = pin.Model()  # coordinates that are not the world's (x, y, phi): the root turned by 0.3 rad
    shifted.addJoint(0, planar_root_joint(), pin.SE3(pin.utils.rotate("z", 0.3), np.zeros(3)), "root")
    with pytest.raises(ModelError, match="world-frame"):
        PlanarRollingConstraint.from_model(shifted, "root", [])
    good = WheelGeometry((0.0, 0.3, 0.2), (0.0, 1.0, 0.0), 0.2, 3)
    with pytest.raises(ModelError, match="at least one wheel"):
        PlanarRollingConstraint(4, 4, 0, 0, [])
    with pytest.raises(ModelError, match="horizontal unit vector"):
        PlanarRollingConstraint(4, 4, 0, 0, [WheelGeometry((0.0, 0.3, 0.2), (0.0, 0.0, 1.0), 0.2, 3)])
    with pytest.raises(ModelError, match="radius 0.0"):
        PlanarRollingConstraint(4, 4, 0, 0, [WheelGeometry((0.0, 0.3, 0.2), (0.0, 1.0, 0.0), 0.0, 3)])
    with pytest.raises(ShapeError, match="velocity index 2"):
        PlanarRollingConstraint(4, 4, 0, 0, [WheelGeometry((0.0, 0.3, 0.2), (0.0, 1.0, 0.0), 0.2, 2)])
    with pytest.raises(ShapeError, match="does not fit nq=2"):
        PlanarRollingConstraint(2, 4, 0, 0, [good])
    with pytest.raises(ShapeError, match="finite 3-vectors"):
        PlanarRollingConstraint(4, 4, 0, 0, [WheelGeometry((0.0, np.nan, 0.2), (0.0, 1.0, 0.0), 0.2, 3)])
    with pytest.raises(ShapeError, match="must have shape"):
        PlanarRollingConstraint(4, 4, 0, 0, [good]).matrix(np.zeros(3))
    with pytest.raises(ShapeError, match="x=0, y=0, turn=2"):
        HeadingFrame(0, 0, 2, 2, np.zeros((1, 4)))
    with pytest.raises(ShapeError, match=r"row pairs \[1\]"):
        HeadingFrame(0, 1, 2, 2, np.zeros((2, 4)), row_pairs=[1])


def test_batched_rnea_is_the_rnea_loop(rng, monkeypatch):
    model = cart()
    data = model.createData()
    q, v, a = random_state(model, rng, 2 * POOL_MIN_STATES)
    loop = np.array([pin.rnea(model, data, *state) for state in zip(q, v, a)])
    np.testing.assert_allclose(batched_rnea(model, q, v, a), loop, atol=TOL, rtol=0)
    monkeypatch.delattr(pin, "rneaInParallel")  # an older Pinocchio: the loop
    np.testing.assert_allclose(batched_rnea(model, q, v, a), loop, atol=TOL, rtol=0)


def test_rank_tolerance_is_relative_above_one_and_absolute_below():
    assert rank_threshold(1e3) == pytest.approx(1e-7) and rank_threshold(0.01) == pytest.approx(1e-10)
    assert matrix_rank(np.diag([1e3, 2e-7])) == 2 and matrix_rank(np.diag([1e3, 0.5e-7])) == 1
    assert matrix_rank(np.diag([1e-3, 5e-11])) == 1  # absolute below 1: 5e-11 <= 1e-10
    assert matrix_rank(np.full((2, 2), 1e-12)) == 0  # rounding noise has no rank
    assert orthogonal_complement(np.diag([1e-3, 5e-11])).shape == (2, 1)


def test_reduced_forward_dynamics_names_its_parts(rng):
    """a = S w + a_p and a is the KKT acceleration; w is the null-space part, not d nu/dt."""
    model = cart()
    data = model.createData()
    c = RollingWheelConstraint(model, CART_WHEELS)
    q, v, _ = random_state(model, rng, 1)
    s = c.null_space(q[0])
    v = s @ (s.T @ v[0])
    force = rng.normal(size=model.nv)
    reduced = reduced_forward_dynamics(model, data, c, s, q[0], v, force)
    a_p = -np.linalg.pinv(c.matrix(q[0])) @ c.drift(q[0], v)
    np.testing.assert_allclose(reduced.a, s @ reduced.null_space_part + a_p, atol=TOL)
    np.testing.assert_allclose(reduced.a, kkt_forward_dynamics(model, data, c, q[0], v, force).a, atol=1e-9)


class _PerState(Actuation):
    """A JointActuation that does not declare its constant heading-frame form: the per-state branch."""

    def __init__(self, inner: JointActuation) -> None:
        self.inner, self.nv, self.names = inner, inner.nv, inner.names

    def matrix(self, q: np.ndarray) -> np.ndarray:
        return self.inner.matrix(q)


@pytest.mark.parametrize(
    "joints", [("wheel_left", "wheel_right", "shoulder", "elbow"), ("wheel_left", "wheel_right", "elbow")]
)
@pytest.mark.parametrize("constant", [True, False])
def test_heading_frame_solve_matches_the_general_solve(joints, constant, rng):
    """Square (exact) and fewer actuators than free motions (least squares, fit residual > 0), both E branches."""
    model = cart()
    act = JointActuation(model, list(joints))
    q, v, a = random_state(model, rng, 30)
    ref = inverse_dynamics(model, RollingWheelConstraint(model, CART_WHEELS), act, q, v, a)
    geometric = PlanarRollingConstraint.from_model(model, "root", CART_WHEELS)
    fast = inverse_dynamics(model, geometric, act if constant else _PerState(act), q, v, a)
    scale = max(1.0, np.max(np.abs(ref.tau)))  # the fit residual is a force: compared on the efforts' scale
    for name in ("tau", "lam", "fit_residual"):
        x, y = getattr(fast, name), getattr(ref, name)
        np.testing.assert_allclose(x, y, atol=AGREE_RTOL * max(scale, np.max(np.abs(y))), rtol=0, err_msg=name)
    if len(joints) < 4:
        assert np.min(ref.fit_residual) > 1e-3  # the motion is not producible: the residual says so


def test_heading_frame_solve_refuses_a_singular_actuation():
    model = cart()
    both_wheels_one_motor = JointActuation(model, ["wheel_left", "wheel_left", "shoulder", "elbow"])
    q, v, a = random_state(model, np.random.default_rng(1), 2)
    geometric = PlanarRollingConstraint.from_model(model, "root", CART_WHEELS)
    for act in (both_wheels_one_motor, _PerState(both_wheels_one_motor)):
        with pytest.raises(ConstraintError, match="singular"):
            inverse_dynamics(model, geometric, act, q, v, a)
