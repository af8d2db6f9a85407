"""Platform motions: the pose (x_F, y_F, phi) of the reference point F in time.

- :class:`PolynomialPlatform`: x, y and phi each an explicit polynomial of
  time, such as the paper's published x_F = 0.1 t, y_F = 0.1 t,
  phi = 0.15 t^2. Nothing makes such a motion respect the no-slip
  constraint; the dynamics report its residual.
- :class:`HeadingFromConstraint`: x and y polynomials of time, with the
  heading integrated from the constraint of Eq. (1),

      phi_dot = (y_F_dot cos phi - x_F_dot sin phi) / l_G,  phi(t0) = phi0,

  so the motion is feasible by construction: phi_dot and phi_ddot are
  evaluated from that formula at the integrated phi, and the residual of
  Eq. (1) vanishes to rounding.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.polynomial import Polynomial
from numpy.typing import ArrayLike, NDArray

from mobman.errors import SingularKinematicsError, TrajectoryError
from mobman.robot.kinematics import SINGULAR_L_G

PlatformState = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
INTEGRATION_TOLERANCE = 1e-12
"""Relative and absolute tolerance of the heading integration [rad]."""
MAX_EVALUATIONS = 500_000
"""The heading and unicycle integrations give up after this many right-hand-side evaluations..."""
MAX_SECONDS = 20.0
"""... or after this many seconds of wall-clock time."""


SOLUTIONS_KEPT = 64
"""Integrations kept per process by their inputs (a sweep's cases share their platform motion)."""
_SOLUTIONS: dict[str, object] = {}


class _TooLong(Exception):
    pass


def _key(*parts: object) -> str:
    """The exact inputs of an integration: names, and numbers by their bits (float.hex: 0.0 and -0.0 apart)."""
    return "|".join(p if isinstance(p, str) else ",".join(float(v).hex() for v in np.ravel(np.asarray(p, dtype=float)))
                    for p in parts)  # fmt: skip


def _times(t: ArrayLike) -> NDArray[np.float64]:
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    if tt.ndim != 1 or not np.all(np.isfinite(tt)):
        raise TrajectoryError("platform sample times must be a finite 1-D array")
    return tt


def _span(t_span: tuple[float, float]) -> tuple[float, float]:
    t0, tf = (float(v) for v in t_span)
    if not (np.isfinite(t0) and np.isfinite(tf) and tf > t0):
        raise TrajectoryError(f"t_span must be increasing and finite, got {t_span}")
    return t0, tf


def _integrate(rate, span: tuple[float, float], y0: list[float], what: str, key: str | None = None,  # type: ignore[no-untyped-def]
               turn: float | None = None):  # fmt: skip
    """Dense DOP853 solution of y' = rate(t, y) over ``span`` at :data:`INTEGRATION_TOLERANCE`; where the rate
    depends on t only (``rate(t)``, vectorised) and ``turn`` bounds how far its direction turns [rad], the
    quadrature :class:`_Quadrature` instead.

    Bounded: more than :data:`MAX_EVALUATIONS` evaluations (a path so fast that the heading turns
    millions of times) is a :class:`TrajectoryError` naming the time reached. ``key``: the exact inputs
    the rate is made of (:func:`_key`); the solution of the same key is computed once per process (the
    last :data:`SOLUTIONS_KEPT` are kept; the same object, so the same samples to the bit).
    """
    if key is not None:  # (the tolerance and the limits too: a test may change them)
        key = _key(key, INTEGRATION_TOLERANCE, MAX_EVALUATIONS, MAX_SECONDS)
        if key in _SOLUTIONS:
            return _SOLUTIONS[key]
    solution = _solve(rate, span, y0, what) if turn is None else _Quadrature(rate, span, y0, turn, what)
    if key is not None:
        if len(_SOLUTIONS) >= SOLUTIONS_KEPT:
            _SOLUTIONS.pop(next(iter(_SOLUTIONS)))
        _SOLUTIONS[key] = solution
    return solution


def _solve(rate, span: tuple[float, float], y0: list[float], what: str):  # type: ignore[no-untyped-def]
    import time

    from scipy.integrate import solve_ivp

    calls = [0, span[0]]
    deadline = time.monotonic() + MAX_SECONDS

    def counted(t, y):  # type: ignore[no-untyped-def]
        calls[0] += 1
        calls[1] = t
        if calls[0] > MAX_EVALUATIONS or (calls[0] % 1000 == 0 and time.monotonic() > deadline):
            raise _TooLong
        return rate(t, y)

    try:
        sol = solve_ivp(counted, span, y0, method="DOP853", dense_output=True,
                        rtol=INTEGRATION_TOLERANCE, atol=INTEGRATION_TOLERANCE)  # fmt: skip
    except _TooLong:
        raise TrajectoryError(
            f"{what} integration gave up after {calls[0]} steps at t={calls[1]:.6g} s of [{span[0]}, "
            f"{span[1]}] s (limits: {MAX_EVALUATIONS} steps, {MAX_SECONDS:g} s): the motion is too fast to "
            "integrate (check the path's speed and the heading it needs)"
        ) from None
    if not sol.success:
        raise TrajectoryError(f"{what} integration failed: {sol.message}")
    return sol.sol


QUADRATURE_NODES = 16
"""Gauss-Legendre nodes per panel of :class:`_Quadrature`."""
PANEL_TURN = 0.25
"""[rad] The most the integrand's direction turns within one panel of :class:`_Quadrature`; over such a panel a
16-node rule integrates u(t) cos(phi(t)) to rounding (its error goes as 0.25^32 / 32!)."""


class _Quadrature:
    """y(t) = y0 + the integral of rate(s) from t0 to t, for a rate of t alone, as a callable (y at times t: (2, n)).

    A unicycle's velocity is such a rate (its heading is a polynomial, known exactly), so its position needs
    no ODE solver (nor SciPy's integrate package: 0.4 CPU s to import): the span is cut into equal panels in
    which the velocity turns by at most :data:`PANEL_TURN` (``turn`` bounds its whole turn [rad]), each
    integrated by the Gauss-Legendre rule of :data:`QUADRATURE_NODES` nodes, and y(t) is the panels before t
    plus the same rule on [panel start, t].
    """

    def __init__(self, rate, span: tuple[float, float], y0: list[float], turn: float, what: str) -> None:  # type: ignore[no-untyped-def]
        t0, tf = span
        panels = max(1, math.ceil((tf - t0) / 0.5), math.ceil(turn / PANEL_TURN))
        if panels * QUADRATURE_NODES > MAX_EVALUATIONS:
            raise TrajectoryError(
                f"{what} integration gave up: its heading turns by {turn:.6g} rad over [{t0}, {tf}] s, "
                f"{panels} panels of {QUADRATURE_NODES} evaluations (limits: {MAX_EVALUATIONS} steps): the motion "
                "is too fast to integrate (check its speed and turn rate)"
            )
        self.rate, self.t0, self.y0 = rate, t0, np.asarray(y0, dtype=float)
        self.nodes, self.weights = np.polynomial.legendre.leggauss(QUADRATURE_NODES)
        self.edges = np.linspace(t0, tf, panels + 1)
        self.step = (tf - t0) / panels
        whole = self._over(self.edges[:-1], self.edges[1:])  # (2, panels)
        self.before = np.concatenate([np.zeros((len(y0), 1)), np.cumsum(whole, axis=1)], axis=1)

    def _over(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
        """The integral of the rate over each [a_i, b_i]: (2, len(a))."""
        mid, half = (a + b) / 2, (b - a) / 2
        values = self.rate(mid[:, None] + half[:, None] * self.nodes)  # (2, n, nodes)
        return (values @ self.weights) * half

    def __call__(self, t: ArrayLike) -> NDArray[np.float64]:
        tt = np.asarray(t, dtype=float)
        k = np.clip(((tt - self.t0) // self.step).astype(int), 0, len(self.edges) - 2)
        return self.y0[:, None] + self.before[:, k] + self._over(self.edges[k], tt)


def _inside(t: ArrayLike, span: tuple[float, float], what: str) -> NDArray[np.float64]:
    tt = _times(t)
    if np.any(tt < span[0] - 1e-12) or np.any(tt > span[1] + 1e-12):
        raise TrajectoryError(
            f"{what} was integrated over [{span[0]}, {span[1]}] s; asked for t in [{tt.min()}, {tt.max()}] s"
        )
    return tt


class PlatformMotion(ABC):
    """A platform pose trajectory."""

    @abstractmethod
    def at(self, t: ArrayLike) -> PlatformState:
        """(pose, velocity, acceleration) at times ``t``, each (len(t), 3): [m, m, rad] and derivatives."""

    def jerk(self, t: ArrayLike) -> NDArray[np.float64] | None:
        """d^3/dt^3 of (x, y, phi) at times ``t``, (len(t), 3) [m/s^3, rad/s^3], or None where the motion does
        not give it (the steering accelerations of steered wheels are then finite differences)."""
        return None


class PolynomialPlatform(PlatformMotion):
    """x(t), y(t), phi(t) given as polynomial coefficients in t (lowest order first)."""

    def __init__(self, x: Sequence[float], y: Sequence[float], phi: Sequence[float]) -> None:
        self.polys = []
        for name, coef in (("x", x), ("y", y), ("phi", phi)):
            arr = np.asarray(coef, dtype=float)
            if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
                raise TrajectoryError(f"platform {name} coefficients must be a non-empty list of finite numbers")
            self.polys.append(Polynomial(arr))
        self._rates = [p.deriv(1) for p in self.polys], [p.deriv(2) for p in self.polys]  # (once, not per call)

    def at(self, t: ArrayLike) -> PlatformState:
        tt = _times(t)
        pose = np.stack([p(tt) for p in self.polys], -1)
        vel = np.stack([p(tt) for p in self._rates[0]], -1)
        acc = np.stack([p(tt) for p in self._rates[1]], -1)
        return pose, vel, acc

    def jerk(self, t: ArrayLike) -> NDArray[np.float64]:
        tt = _times(t)
        return np.stack([p.deriv(3)(tt) for p in self.polys], -1)


def published_platform() -> PolynomialPlatform:
    """The paper's platform motion: x_F = 0.1 t, y_F = 0.1 t, phi = 0.15 t^2."""
    return PolynomialPlatform([0.0, 0.1], [0.0, 0.1], [0.0, 0.0, 0.15])


class HeadingAlongPath(PlatformMotion):
    """A path of F, x(t) and y(t) from any platform motion, with phi integrated from Eq. (1).

    Args:
        path: its x and y (and their derivatives) are used; its phi is ignored.
        l_G: distance from the wheel axle to F [m]; 0 is singular.
        t_span: (t0, tf) over which phi is integrated [s].
        phi0: heading at t0 [rad].
    """

    def __init__(
        self, path: PlatformMotion, l_G: float, t_span: tuple[float, float], phi0: float = 0.0, key: str | None = None
    ) -> None:
        if abs(l_G) < SINGULAR_L_G:
            raise SingularKinematicsError(
                f"cannot integrate the heading: l_G={l_G} m puts F on the wheel axle, "
                "where Eq. (1) does not determine phi_dot"
            )
        self.span = _span(t_span)
        self.path, self.l_G = path, float(l_G)

        def rate(t: float, phi: NDArray[np.float64]) -> NDArray[np.float64]:
            vel = path.at([t])[1][0]
            return (vel[1] * np.cos(phi) - vel[0] * np.sin(phi)) / self.l_G

        self._phi = _integrate(rate, self.span, [float(phi0)], "heading",
                               None if key is None else _key(key, self.l_G, self.span, phi0))  # fmt: skip

    def at(self, t: ArrayLike) -> PlatformState:
        tt = _inside(t, self.span, "heading")
        (x, y, _), (xd, yd, _), (xdd, ydd, _) = (s.T for s in self.path.at(tt))
        phi = self._phi(np.clip(tt, *self.span))[0]
        c, s = np.cos(phi), np.sin(phi)
        phid = (yd * c - xd * s) / self.l_G
        phidd = (ydd * c - xdd * s - (yd * s + xd * c) * phid) / self.l_G
        return (
            np.stack([x, y, phi], -1),
            np.stack([xd, yd, phid], -1),
            np.stack([xdd, ydd, phidd], -1),
        )


class HeadingFromConstraint(HeadingAlongPath):
    """x(t), y(t) polynomial coefficients [m, m/s, ...] (lowest order first), phi from Eq. (1)."""

    def __init__(
        self, x: Sequence[float], y: Sequence[float], l_G: float, t_span: tuple[float, float], phi0: float = 0.0
    ) -> None:
        path = PolynomialPlatform(x, y, [0.0])
        super().__init__(path, l_G, t_span, phi0, _key("polynomial", path.polys[0].coef, "y", path.polys[1].coef))


def _clamped_splines(points: Sequence[Sequence[float]], what: str, width: int = 3):  # type: ignore[no-untyped-def]
    """(t0, tf, clamped cubic splines of each column after t) of waypoint rows [t, ...] of ``width``, checked."""
    from scipy.interpolate import CubicSpline

    arr = np.asarray(points, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != width or len(arr) < 2:
        raise TrajectoryError(f"{what}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise TrajectoryError("waypoints hold NaN or infinite values")
    step = np.diff(arr[:, 0])
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0])
        raise TrajectoryError(f"waypoint times must increase strictly: {arr[i + 1, 0]} s follows {arr[i, 0]} s")
    return float(arr[0, 0]), float(arr[-1, 0]), [CubicSpline(arr[:, 0], arr[:, k], bc_type="clamped")
                                                 for k in range(1, width)]  # fmt: skip


class WaypointPath(PlatformMotion):
    """F through waypoints (t_i, x_i, y_i): a clamped cubic spline, at rest at the first and last waypoint.

    Its phi is 0: use it as the path of :class:`HeadingAlongPath`.
    """

    def __init__(self, points: Sequence[Sequence[float]]) -> None:
        self.t0, self.tf, self.splines = _clamped_splines(points, "waypoints must be at least two [t, x, y] triples")

    def at(self, t: ArrayLike) -> PlatformState:
        tt = np.clip(_times(t), self.t0, self.tf)
        out = []
        for order in range(3):
            values = [s(tt, order) for s in self.splines]
            out.append(np.stack([*values, np.zeros_like(tt)], -1))
        return out[0], out[1], out[2]


def feasible_paper_platform(l_G: float, t_span: tuple[float, float]) -> HeadingFromConstraint:
    """The published path of F (x_F = y_F = 0.1 t) with phi from Eq. (1), phi(0) = 0."""
    return HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], l_G, t_span, 0.0)


class Unicycle(PlatformMotion):
    """Forward speed u(t) of the axle midpoint and turn rate w(t), integrated: feasible by construction.

    F lies l_G ahead of the axle midpoint, so v_F = u e(phi) + l_G w n(phi);
    phi = phi0 + integral of w (exact), x and y by Gauss-Legendre quadrature of
    that velocity (:class:`_Quadrature`, to rounding), and the derivatives from those formulas.

    Args:
        speed, turn_rate: polynomial coefficients in t [m/s, rad/s, ...], lowest order first.
        l_G: distance of F ahead of the axle midpoint [m] (0 allowed).
        t_span: (t0, tf) [s]; pose0: (x_F, y_F, phi) at t0.
    """

    def __init__(
        self,
        speed: Sequence[float],
        turn_rate: Sequence[float],
        l_G: float,
        t_span: tuple[float, float],
        pose0: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        self.span = _span(t_span)
        polys = PolynomialPlatform(speed, turn_rate, [0.0]).polys
        self.u, self.w = polys[0], polys[1]
        self.l_G = float(l_G)
        x0, y0, phi0 = (float(v) for v in pose0)
        self.heading = self.w.integ(1, lbnd=self.span[0], k=phi0)

        def rate(t: NDArray[np.float64]) -> NDArray[np.float64]:
            phi, u, w = self.heading(t), self.u(t), self.w(t)
            c, s = np.cos(phi), np.sin(phi)
            return np.stack([u * c - self.l_G * w * s, u * s + self.l_G * w * c])

        # How far the velocity turns: the heading's travel, bounded from 2049 samples (and at least their step's
        # worth beyond, for a turn rate that peaks between them)
        grid = np.linspace(*self.span, 2049)
        turn = float(np.sum(np.abs(np.diff(self.heading(grid))))) + float(np.max(np.abs(self.w(grid)))) * (
            grid[1] - grid[0])
        self._xy = _integrate(rate, self.span, [x0, y0], "unicycle",
                              _key("unicycle", self.u.coef, "w", self.w.coef, self.l_G, self.span, pose0),
                              turn=turn)  # fmt: skip
        self._rates = self.u.deriv(1), self.w.deriv(1)

    def at(self, t: ArrayLike) -> PlatformState:
        tt = _inside(t, self.span, "the unicycle")
        phi, u, w = self.heading(tt), self.u(tt), self.w(tt)
        ud, wd = self._rates[0](tt), self._rates[1](tt)
        c, s, lg = np.cos(phi), np.sin(phi), self.l_G
        x, y = self._xy(np.clip(tt, *self.span))
        xd, yd = u * c - lg * w * s, u * s + lg * w * c
        xdd = ud * c - u * w * s - lg * (wd * s + w * w * c)
        ydd = ud * s + u * w * c + lg * (wd * c - w * w * s)
        return np.stack([x, y, phi], -1), np.stack([xd, yd, w], -1), np.stack([xdd, ydd, wd], -1)


class AxisPlatform(PlatformMotion):
    """x(t), y(t) and phi(t) each its own single-axis trajectory: a holonomic base's motion (mecanum, casters).

    Each part has ``at(t) -> (pos, vel, acc, jerk)`` with one column (a ``soft_motion`` or ``poly7`` of one axis,
    :class:`mobman.motion.Hold`, :class:`AxisPolynomial`...): the platform moves sideways, ahead and turns
    independently. A differential drive cannot follow such a motion unless it satisfies Eq. (1); its
    residual says how far it is from it.
    """

    def __init__(self, x: object, y: object, phi: object) -> None:
        self.parts = (x, y, phi)
        for name, part in zip(("x", "y", "phi"), self.parts):
            if not callable(getattr(part, "at", None)):
                raise TrajectoryError(f"platform {name} must be a trajectory with at(t), got {type(part).__name__}")

    def at(self, t: ArrayLike) -> PlatformState:
        tt = _times(t)
        samples = [part.at(tt) for part in self.parts]  # type: ignore[attr-defined]
        out = [np.hstack([np.asarray(s[k], dtype=float).reshape(len(tt), -1)[:, :1] for s in samples])
               for k in range(3)]  # fmt: skip
        return out[0], out[1], out[2]

    def jerk(self, t: ArrayLike) -> NDArray[np.float64] | None:
        """Each part's jerk (the fourth of its ``at``), or None when a part gives none."""
        tt = _times(t)
        samples = [part.at(tt) for part in self.parts]  # type: ignore[attr-defined]
        if any(len(s) < 4 for s in samples):
            return None
        return np.hstack([np.asarray(s[3], dtype=float).reshape(len(tt), -1)[:, :1] for s in samples])


class AxisPolynomial:
    """One axis as polynomial coefficients in t (lowest order first): ``at(t) -> (pos, vel, acc, jerk)``."""

    def __init__(self, coef: Sequence[float], name: str = "axis") -> None:
        arr = np.asarray(coef, dtype=float)
        if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
            raise TrajectoryError(f"platform {name} coefficients must be a non-empty list of finite numbers")
        self.poly = Polynomial(arr)

    def at(self, t: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        tt = _times(t)
        return tuple(self.poly.deriv(k)(tt)[:, None] if k else self.poly(tt)[:, None] for k in range(4))


class PoseWaypoints(PlatformMotion):
    """The pose through waypoints (t_i, x_i, y_i, phi_i): a clamped cubic spline per axis, at rest at both ends."""

    def __init__(self, points: Sequence[Sequence[float]]) -> None:
        self.t0, self.tf, self.splines = _clamped_splines(points, "pose waypoints must be at least two [t, x, y, phi]",
                                                          width=4)  # fmt: skip

    def at(self, t: ArrayLike) -> PlatformState:
        tt = _times(t)
        inside = np.clip(tt, self.t0, self.tf)
        out = []
        for order in range(3):
            values = np.stack([s(inside, order) for s in self.splines], -1)
            if order:  # at rest outside the span
                values[(tt < self.t0) | (tt > self.tf)] = 0.0
            out.append(values)
        return out[0], out[1], out[2]
