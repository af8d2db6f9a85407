"""Ground conditions of a retiming as linear rows of the TOPP-RA stages: tip-over, friction, normal loads.

Along a path with a time law s(t), every quantity of the contact analysis
(:mod:`mobman.contact`) is built from

    y = [F_ground (3), N_ground about the centre of mass (3), tau_l, tau_r, spin_l, spin_r, lambda]

(the ground wrench of :mod:`mobman.contact.wrench`, the drive wheels' motor
torques, the torques their own bodies take, and the lateral force of Eq. (14)).
Like the efforts, y is affine in (s'', s'^2) at each path point:
F = dh/dt - m g with dh/dt(q, q_s s', q_s s'' + q_ss s'^2) = dh(q, 0, q_s) s''
+ dh(q, q_s, q_ss) s'^2 (the centroidal momentum's rate is linear in the
acceleration and quadratic in the velocity), so y = y_a s'' + y_b s'^2 + y_c.

Each ground condition is a homogeneous linear function of y whose coefficients
depend on the configuration q alone, G(q) y <= 0, with Z(q) y = [F_z, F_z p_x,
F_z p_y] (p the ZMP in the root frame, x ahead; Z is exact: F_z p = F_z (c - o)
- h F_xy - (N_y, -N_x) rotated into the root frame):

- tip-over, per edge e of the support polygon (inward unit normal n_e through
  vertex v_e): n_e . (F_z p) - (n_e . v_e + M) F_z >= 0, the ZMP at least M
  inside the edge (the polygon shrunk by the tip margin M; exact, no
  linearisation);
- normal loads: the drive wheels' minimum-norm loads N = A^+ Z y of
  :func:`mobman.contact.minimum_norm_loads` are >= 0 (exact; a wheel that
  lifts cannot carry its traction). The casters' are not bounded: a caster
  whose minimum-norm load would be negative lifts under the unilateral rule
  while the robot stands (the ZMP inside the polygon is what keeps it up);
- friction of each drive wheel k: the longitudinal force (tau_k - spin_k) / r
  and the lateral share lambda N_k / (N_l + N_r) inside the pyramid inscribed
  in the cone of radius mu (1 - friction margin) N_k (P facets, each
  d_j . F_t <= mu (1 - margin) cos(pi / P) N_k, its vertices on the wheel's axes). The lateral share is the one
  nonlinearity: it is **linearised once per grid point** by fixing N_k / (N_l + N_r)
  at its value in a reference time law (at rest before the first solve, then
  the previous solve's), which makes the row linear in y.

The rows are divided by the robot's weight m g, so tip rows are in metres
and the others in fractions of the weight. The dense checks of
:mod:`mobman.retime.optimal` evaluate them with the exact share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from mobman.analysis.contact.geometry import ContactGeometry, contact_geometry
from mobman.dynamics.inverse import wheels_have_inertia
from mobman.motion import Motion
from mobman.retime.path import PathCoefficients
from mobman.retime.reachability import RetimeError
from mobman.robot.kinematics import wheel_accelerations, wheel_rates
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]
FACETS = 8
"""Facets of the friction pyramid inscribed in each wheel's friction cone. Its vertices lie on the wheel's
axes, so a purely longitudinal or lateral force may use the whole cone; between them it keeps at least
cos(pi/8) = 92 % of it (16 facets would keep 98 % at twice the rows; a stage's cost grows with their square)."""
Y_SIZE = 11
"""Quantities in y: ground force (3), moment (3), drive torques (2), wheel spin torques (2), lambda."""
FORCE, MOMENT, TAU, SPIN, LAMBDA = slice(0, 3), slice(3, 6), 6, 8, 10


@dataclass(frozen=True)
class GroundOptions:
    """What the ground must allow: friction coefficient and margins.

    Attributes:
        mu: friction coefficient of the drive wheels on the ground [-].
        tip_margin: the least distance of the ZMP inside the support polygon [m] (0: on its edge).
        friction_margin: friction usage stays <= 1 - friction_margin [-], in [0, 1).
    """

    mu: float
    tip_margin: float = 0.0
    friction_margin: float = 0.0

    def __post_init__(self) -> None:
        if not (isinstance(self.mu, (int, float)) and math.isfinite(self.mu) and self.mu > 0):
            raise RetimeError(f"the friction coefficient mu must be positive and finite, got {self.mu!r}")
        if not (math.isfinite(self.tip_margin) and self.tip_margin >= 0):
            raise RetimeError(f"the tip margin must be a distance >= 0 [m] (--tip-margin), got {self.tip_margin!r}")
        if not (math.isfinite(self.friction_margin) and 0 <= self.friction_margin < 1):
            raise RetimeError(
                f"the friction margin must be in [0, 1) (--friction-margin: usage <= 1 - margin), "
                f"got {self.friction_margin!r}"
            )


@dataclass(frozen=True)
class GroundPath:
    """The ground quantities along path points: y = y_a s'' + y_b s'^2 + y_c and the configuration terms.

    Attributes:
        ya, yb, yc: (N, 11) coefficients of y.
        z: (N, 3, 11) Z(q): y -> [F_z, F_z p_x, F_z p_y] (root frame) [N, N m, N m].
        geometry: contacts and support polygon; options: mu and margins; weight: m g [N]; radius: wheel radius [m].
        names, kinds: per row (R = P edges + 2 drive wheels + 2 FACETS), for the summary.
        static_rows: (N, R) the rows at rest (their scale for the utilisation).
    """

    ya: Arr
    yb: Arr
    yc: Arr
    z: Arr
    geometry: ContactGeometry
    options: GroundOptions
    weight: float
    radius: float
    names: tuple[str, ...]
    kinds: tuple[str, ...]

    @property
    def loads_matrix(self) -> Arr:
        """(K, 3) A^+ of the minimum-norm load rule: N = A^+ [F_z, F_z p_x, F_z p_y]."""
        pts = self.geometry.points[:, :2]
        return np.linalg.pinv(np.vstack([np.ones(len(pts)), pts.T]))

    def pressure(self, y: Arr, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        """(n, 3) Z y = [F_z, F_z p_x, F_z p_y] for quantities y (n, 11) at the points ``rows`` [N, N m]."""
        return np.sum(self.z[rows] * y[:, None, :], axis=-1)

    def loads(self, y: Arr, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        """(n, K) normal loads [N] for quantities y (n, 11) at the points ``rows``."""
        return self.pressure(y, rows) @ self.loads_matrix.T

    def share(self, y: Arr, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        """(n, 2) each drive wheel's share N_k / (N_l + N_r) of the lateral force (equal where both carry nothing)."""
        n = self.loads(y, rows)[:, list(self.geometry.drive)]
        total = n.sum(axis=1, keepdims=True)
        return np.divide(n, total, out=np.full_like(n, 0.5), where=np.abs(total) > 0)

    def _edges(self) -> tuple[Arr, Arr]:
        """Inward unit normals (P, 2) of the support polygon's edges and their offsets n . v + M (P,) [m]."""
        poly = self.geometry.polygon
        edge = np.roll(poly, -1, axis=0) - poly
        normal = np.stack([-edge[:, 1], edge[:, 0]], -1) / np.linalg.norm(edge, axis=1)[:, None]
        return normal, np.sum(normal * poly, axis=1) + self.options.tip_margin

    def _facets(self) -> tuple[Arr, float]:
        """Unit normals (P, 2) of the friction pyramid's facets and their reach mu (1 - margin) cos(pi / P)."""
        angles = 2.0 * np.pi * (np.arange(FACETS) + 0.5) / FACETS  # vertices at 0, 90, 180, 270 degrees
        reach = self.options.mu * (1.0 - self.options.friction_margin) * np.cos(np.pi / FACETS)
        return np.stack([np.cos(angles), np.sin(angles)], -1), float(reach)

    def matrix(self, share: Arr, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        """(n, R, 11) G: the ground rows G y <= 0 at the points ``rows`` with the drive wheels' ``share`` (n, 2)."""
        z = self.z[rows]
        n = len(z)
        normal, offset = self._edges()
        tip = -(np.einsum("ej,njy->ney", normal, z[:, 1:]) - offset[None, :, None] * z[:, None, 0])
        loads = np.einsum("kj,njy->nky", self.loads_matrix, z)
        d, reach = self._facets()
        friction = []
        for k in range(2):
            traction = np.zeros((n, 2, Y_SIZE))
            traction[:, 0, TAU + k] = 1.0 / self.radius
            traction[:, 0, SPIN + k] = -1.0 / self.radius
            traction[:, 1, LAMBDA] = share[:, k]
            friction.append(np.einsum("pj,njy->npy", d, traction) - reach * loads[:, None, self.geometry.drive[k]])
        drive = list(self.geometry.drive)
        return np.concatenate([tip, -loads[:, drive], *friction], axis=1) / self.weight

    def exact_rows(self, y: Arr, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        """(n, R) the ground rows at quantities y (n, 11), the lateral share taken from y itself.

        The same rows as ``matrix(share(y)) @ y``, evaluated directly.
        """
        zy = self.pressure(y, rows)
        normal, offset = self._edges()
        tip = -(zy[:, 1:] @ normal.T - zy[:, :1] * offset[None, :])
        loads = zy @ self.loads_matrix.T
        drive = list(self.geometry.drive)
        wheel = loads[:, drive]
        total = wheel.sum(axis=1, keepdims=True)
        share = np.divide(wheel, total, out=np.full_like(wheel, 0.5), where=np.abs(total) > 0)
        d, reach = self._facets()
        friction = []
        for k in range(2):
            traction = np.stack([(y[:, TAU + k] - y[:, SPIN + k]) / self.radius, y[:, LAMBDA] * share[:, k]], -1)
            friction.append(traction @ d.T - reach * wheel[:, k : k + 1])
        return np.hstack([tip, -wheel, *friction]) / self.weight


def _centroidal(model: pin.Model, q: Arr, v: Arr, a: Arr) -> tuple[Arr, Arr]:
    data = model.createData()
    dh, com = np.empty((len(q), 6)), np.empty((len(q), 3))
    for i in range(len(q)):  # Pinocchio has no batched centroidal call
        dh[i] = pin.computeCentroidalMomentumTimeVariation(model, data, q[i], v[i], a[i]).vector
        com[i] = data.com[0]
    return dh, com


def ground_path(
    robot: Robot,
    path: Motion,
    wheel_angle: Arr,
    efforts: tuple[Arr, Arr, Arr],
    options: GroundOptions,
    geometry: ContactGeometry | None = None,
) -> GroundPath:
    """The ground quantities along the path samples ``path`` (its t is s, derivatives q_s and q_ss).

    ``wheel_angle`` (N, 2) [rad] and ``efforts`` (a, b, c) of :func:`mobman.retime.path_coefficients` at the
    same samples (columns: the actuators, then lambda). Raises :class:`mobman.contact.ContactError` when the
    robot has no support polygon.
    """
    geom = contact_geometry(robot) if geometry is None else geometry
    model = robot.model
    q, qs, qss = path.q, path.q_dot, path.q_ddot
    n = len(q)
    r, b = robot.wheels[0].radius, robot.track
    phi = q[:, 2]
    zero = np.zeros_like(qs)
    idx = [model.joints[model.getJointId(w.joint)].idx_v for w in robot.wheels]
    spinning = wheels_have_inertia(robot)
    parts = []
    com = np.zeros((n, 3))
    for v, acc in ((zero, qs), (qs, qss), (zero, zero)):  # s'' term, s'^2 term, at rest
        rate = wheel_rates(phi, v[:, :3], r=r, b=b)
        wacc = wheel_accelerations(phi, v[:, :3], acc[:, :3], r=r, b=b)
        qf, vf, af = robot.full_state(q, v, acc, wheel_angle, rate, wacc)
        dh, com = _centroidal(model, qf, vf, af)
        spin = np.zeros((n, 2))
        if spinning:
            data = model.createData()
            spin = np.array([pin.rnea(model, data, qf[i], vf[i], af[i])[idx] for i in range(n)]).reshape(n, 2)
        parts.append(np.hstack([dh, spin]))
    mass = float(pin.computeTotalMass(model))
    gravity = np.asarray(model.gravity.linear)
    parts[2][:, :3] -= mass * gravity  # F = dh/dt - m g
    a, bb, c = efforts
    ya, yb, yc = (np.hstack([p[:, :6], e[:, :2], p[:, 6:], e[:, -1:]]) for p, e in zip(parts, (a, bb, c)))
    z = pressure_map(q, com, geom.ground_z, Y_SIZE)
    poly = geom.polygon
    point_names = {(round(float(p[0]), 12), round(float(p[1]), 12)): name for p, name in zip(geom.points, geom.names)}
    vertex = [point_names.get((round(float(p[0]), 12), round(float(p[1]), 12)), "?") for p in poly]
    names = [f"edge {vertex[e]}-{vertex[(e + 1) % len(poly)]}" for e in range(len(poly))]
    kinds = ["tip-over"] * len(poly)
    names += [geom.names[k] for k in geom.drive]
    kinds += ["normal load"] * 2
    for k in range(2):
        names += [geom.names[geom.drive[k]]] * FACETS
        kinds += ["friction"] * FACETS
    return GroundPath(ya, yb, yc, z, geom, options, mass * float(np.linalg.norm(gravity)), r, tuple(names),
                      tuple(kinds))  # fmt: skip


@dataclass(frozen=True)
class BaseGroundPath(GroundPath):
    """The ground rows on an ideal base that is not a differential drive (mecanum, steered, caster).

    y = [F_ground (3), N_ground about the centre of mass (3), each wheel's world (x, y) ground force (2 W)]:
    the wheel forces come from the multipliers of that wheel's rows (:mod:`mobman.analysis.contact.wheels`:
    a Swedish wheel's along its roller axis), affine in (s'', s'^2) like the efforts, so the friction rows
    are exactly linear in y (no share to linearise). The contacts move with the steering angles and caster
    swivels, which are functions of s (:mod:`mobman.retime.path`): each path point has its own contacts, its
    own minimum-norm load map and its own support polygon (padded to a common number of edges by repeating
    its last edge, a duplicate row).

    Attributes (beyond :class:`GroundPath`'s):
        spread: (N, K, 3) the minimum-norm load map of each point: N = spread @ Z y.
        normals, offsets: (N, P, 2) inward unit edge normals and (N, P) n . v + tip margin of its polygon.
        wheels: W, the wheels (the first W contacts).
    """

    spread: Arr = field(default_factory=lambda: np.zeros((0, 0, 3)))
    normals: Arr = field(default_factory=lambda: np.zeros((0, 0, 2)))
    offsets: Arr = field(default_factory=lambda: np.zeros((0, 0)))
    wheels: int = 0

    def loads(self, y: Arr, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        return np.einsum("nkj,nj->nk", self.spread[rows], self.pressure(y, rows))

    def share(self, y: Arr, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        """No share: every wheel's force is its own (an empty (n, 0) array for the callers that pass one)."""
        return np.zeros((len(y), 0))

    def matrix(self, share: Arr | None, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        z = self.z[rows]
        n, size = len(z), z.shape[-1]
        normals, offsets = self.normals[rows], self.offsets[rows]
        tip = -(np.einsum("nej,njy->ney", normals, z[:, 1:]) - offsets[:, :, None] * z[:, None, 0])
        loads = np.einsum("nkj,njy->nky", self.spread[rows], z)[:, : self.wheels]
        d, reach = self._facets()
        friction = []
        for k in range(self.wheels):
            force = np.zeros((n, 2, size))
            force[:, 0, 6 + 2 * k] = force[:, 1, 7 + 2 * k] = 1.0
            friction.append(np.einsum("pj,njy->npy", d, force) - reach * loads[:, None, k])
        return np.concatenate([tip, -loads, *friction], axis=1) / self.weight

    def exact_rows(self, y: Arr, rows: slice | NDArray[np.int64] = slice(None)) -> Arr:
        return np.einsum("nry,ny->nr", self.matrix(None, rows), y)


def base_ground_path(
    robot: Robot,
    co: PathCoefficients,
    options: GroundOptions,
    geometry: ContactGeometry | None = None,
) -> BaseGroundPath:
    """:class:`BaseGroundPath` along the path samples of ``co`` (:func:`mobman.retime.path.base_coefficients`)."""
    from mobman.analysis.contact.geometry import carried_points, convex_hull
    from mobman.analysis.contact.wheels import wheel_frames_at, world_wheel_forces

    if co.states is None or co.lam is None:
        raise RetimeError("the ground rows of this base need the path coefficients of mobman.retime.path")
    geom = contact_geometry(robot) if geometry is None else geometry
    model = robot.model
    qq, vv, aa = co.states
    n = len(co.s)
    frames = wheel_frames_at(robot, qq[:n])
    w = len(robot.wheels)
    forces = [world_wheel_forces(robot, lam, frames.world_axis).reshape(n, 2 * w) for lam in co.lam]  # a, b, c
    dh, com = _centroidal(model, qq, vv, aa)
    parts = [dh[n : 2 * n], dh[2 * n :], dh[:n].copy()]  # the s'' term (+ c), the s'^2 term (+ c), at rest
    parts[0] -= dh[:n]
    parts[1] -= dh[:n]
    mass = float(pin.computeTotalMass(model))
    gravity = np.asarray(model.gravity.linear)
    parts[2][:, :3] -= mass * gravity  # F = dh/dt - m g
    ya, yb, yc = (np.hstack([p, f]) for p, f in zip(parts, forces))
    q = co.path.q
    z = pressure_map(q, com[:n], geom.ground_z, 6 + 2 * w)
    points = np.repeat(geom.points[None, :, :2], n, 0)
    points[:, :w] = frames.contact
    carried, at = carried_points(robot, geom, qq[:n])  # shapes a steering joint turns
    points[:, carried] = at
    basis = np.concatenate([np.ones((n, 1, len(geom.names))), np.swapaxes(points, 1, 2)], 1)  # (N, 3, K)
    spread = np.linalg.pinv(basis)  # (N, K, 3)
    polygons = [convex_hull(p) for p in points]
    edges = max(len(p) for p in polygons)
    normals, offsets = np.zeros((n, edges, 2)), np.zeros((n, edges))
    for i, poly in enumerate(polygons):
        edge = np.roll(poly, -1, axis=0) - poly
        normal = np.stack([-edge[:, 1], edge[:, 0]], -1) / np.linalg.norm(edge, axis=1)[:, None]
        offset = np.sum(normal * poly, axis=1) + options.tip_margin
        pad = edges - len(poly)
        normals[i] = np.vstack([normal, np.repeat(normal[-1:], pad, 0)])
        offsets[i] = np.append(offset, np.repeat(offset[-1], pad))
    wheel_names = geom.names[:w]
    names = [f"support polygon edge {e + 1}" for e in range(edges)] + list(wheel_names)
    kinds = ["tip-over"] * edges + ["normal load"] * w
    for name in wheel_names:
        names += [name] * FACETS
        kinds += ["friction"] * FACETS
    return BaseGroundPath(ya, yb, yc, z, geom, options, mass * float(np.linalg.norm(gravity)), robot.wheels[0].radius,
                          tuple(names), tuple(kinds), spread, normals, offsets, w)  # fmt: skip


def pressure_map(q: Arr, com: Arr, ground_z: float, size: int) -> Arr:
    """(N, 3, size) Z(q): y -> [F_z, F_z p_x, F_z p_y] in the root frame, y's first six entries the ground force
    and its moment about the centre of mass (module docstring)."""
    n = len(q)
    z = np.zeros((n, 3, size))
    h = com[:, 2] - ground_z
    dx, dy = com[:, 0] - q[:, 0], com[:, 1] - q[:, 1]
    z[:, 0, 2] = 1.0
    world = np.zeros((n, 2, size))  # F_z (p - o) in the world: (c - o) F_z - h F_xy - (N_y, -N_x)
    world[:, 0, 2], world[:, 0, 0], world[:, 0, 4] = dx, -h, -1.0
    world[:, 1, 2], world[:, 1, 1], world[:, 1, 3] = dy, -h, 1.0
    cos, sin = np.cos(q[:, 2])[:, None], np.sin(q[:, 2])[:, None]
    z[:, 1] = cos * world[:, 0] + sin * world[:, 1]  # R^T: world -> root frame
    z[:, 2] = -sin * world[:, 0] + cos * world[:, 1]
    return z
