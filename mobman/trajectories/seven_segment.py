"""Soft motion: the 7-segment jerk-bounded profile of Eq. (15)-(17).

Each axis follows seven cubic segments whose jerk is +-J_max or 0
(Broquere et al. 2009): segments 1, 3, 5 and 7 change the acceleration at
+-J_max (Eq. (15)), segments 2 and 6 hold it at +-A_max (Eq. (16)) and
segment 4 cruises at the peak velocity (Eq. (17)). Any segment may be
empty. Profiles are time-optimal (:mod:`mobman.trajectories.jerk.one_axis`)
for any boundary velocity and acceleration inside the limits.

Several axes:

- ``synchronize=True`` (default): every axis arrives at the slowest axis's
  time-optimal duration, or at ``duration`` when that is given and longer.
  Rest-to-rest moves then share the same seven intervals and follow a
  straight line in joint space, as Broquere's planner does, whenever the
  straight line can be that fast (it always can when the axes' limits are
  proportional, e.g. equal); otherwise, and for moves with non-zero
  boundary states, each axis is time-synchronised on its own (like
  ruckig's phase synchronisation falling back to time synchronisation).
- ``synchronize=False``: each axis is an independent problem with its own
  duration (``traj.durations``), planned in one call (batch mode).

Every axis is planned by the same kernel (:mod:`mobman.trajectories.jerk.one_axis`,
through :mod:`mobman.trajectories.jerk.planner`); one axis given as plain
numbers goes without arrays (no per-call array overhead).

Evaluation is exact and vectorised over time and axes. Outside its span
[0, duration of the axis] an axis continues with its boundary acceleration
(zero jerk), the rule of every joint trajectory here and of ruckig's
``at_time`` past the duration: after the end p = pf + vf dt + af dt^2/2,
v = vf + af dt, a = af (dt = t - duration), and likewise backwards from the
start state before 0. A profile that ends at rest therefore holds its goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import TrajectoryError
from mobman.trajectories.jerk import jerk_limited, one_axis, planner
from mobman.trajectories.jerk.fixed_duration import fixed_duration
from mobman.trajectories.jerk.jerk_limited import PATTERN

State = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
LIMIT_SLACK = 1e-12  # boundary states may exceed a limit by this fraction (rounding)
_REAL = frozenset((float, int, np.float64))  # argument types of the float planner
EVAL_CHUNK = 1 << 14  # samples x axes evaluated at once (blocks that stay in cache)


def rest_to_rest_segments(d: ArrayLike, jmax: ArrayLike, amax: ArrayLike, vmax: ArrayLike) -> NDArray[np.float64]:
    """Time-optimal segment durations (..., 7) [s] for rest-to-rest moves of d >= 0 (closed form,
    :func:`mobman.trajectories.jerk.one_axis.rest_to_rest`; the arguments broadcast)."""
    d, j, a, v = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (d, jmax, amax, vmax)))
    seg = jerk_limited.rest_to_rest(d.ravel(), j.ravel(), a.ravel(), v.ravel())
    return seg.reshape(d.shape + (7,))


@dataclass(frozen=True)
class SoftMotion:
    """A 7-segment profile per axis.

    Attributes:
        start: initial position per axis (n_axes,).
        segment_durations: (n_axes, 7) [s].
        segment_jerks: (n_axes, 7), the constant jerk of each segment [unit/s^3].
        v0, a0: initial velocity and acceleration per axis.
    """

    start: NDArray[np.float64]
    segment_durations: NDArray[np.float64]
    segment_jerks: NDArray[np.float64]
    v0: NDArray[np.float64]
    a0: NDArray[np.float64]

    @property
    def n_axes(self) -> int:
        return self.start.shape[0]

    @property
    def durations(self) -> NDArray[np.float64]:
        """Each axis's duration [s], (n_axes,)."""
        return self.segment_durations.sum(axis=1)

    @property
    def duration(self) -> float:
        """Time until every axis has arrived [s]."""
        return float(self.durations.max()) if self.n_axes else 0.0

    @cached_property
    def _knots(self) -> tuple[NDArray[np.float64], ...]:
        """Segment start times and the state (p, v, a) at each segment start: (n_axes, 8) each."""
        dt, jk = self.segment_durations, self.segment_jerks
        n = self.n_axes
        t = np.zeros((n, 8))
        p, v, a = (np.zeros((n, 8)) for _ in range(3))
        p[:, 0], v[:, 0], a[:, 0] = self.start, self.v0, self.a0
        for k in range(7):
            h = dt[:, k]
            t[:, k + 1] = t[:, k] + h
            a[:, k + 1] = a[:, k] + jk[:, k] * h
            v[:, k + 1] = v[:, k] + a[:, k] * h + jk[:, k] * h**2 / 2
            p[:, k + 1] = p[:, k] + v[:, k] * h + a[:, k] * h**2 / 2 + jk[:, k] * h**3 / 6
        return t, p, v, a

    @cached_property
    def _table(self) -> NDArray[np.float64]:
        """(5, n_axes * 9): start time, p, v, a and jerk of each piece, flattened for ``take``.

        Per axis: the extrapolation before 0 (start state, no jerk), the seven segments, and the
        extrapolation after the end (end state, no jerk).
        """
        t, p, v, a = self._knots
        n = self.n_axes
        zero = np.zeros((n, 1))
        pieces = [
            np.hstack([zero, t]),
            np.hstack([p[:, :1], p]),
            np.hstack([v[:, :1], v]),
            np.hstack([a[:, :1], a]),
            np.hstack([zero, self.segment_jerks, zero]),
        ]
        return np.stack(pieces).reshape(5, -1)

    def at(self, t: ArrayLike) -> State:
        """Position, velocity, acceleration and jerk at ``t`` [s].

        ``t`` a float gives arrays of shape (n_axes,), an array gives
        (len(t), n_axes). Outside [0, duration of the axis] the axis
        continues with its boundary acceleration and zero jerk.
        """
        t_arr = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t_arr)):
            raise TrajectoryError("sample times must be finite")
        scalar = t_arr.ndim == 0
        tt = np.atleast_1d(t_arr).ravel()
        out = [np.empty((len(tt), self.n_axes)) for _ in range(4)]
        # Blocks of samples x axes that stay in cache.
        cols = min(self.n_axes, EVAL_CHUNK) or 1
        rows = max(1, EVAL_CHUNK // cols)
        for c0 in range(0, self.n_axes, cols):
            axes = slice(c0, c0 + cols)
            for r0 in range(0, len(tt), rows):
                block = self._evaluate(tt[r0 : r0 + rows], axes)
                for dst, src in zip(out, block):
                    dst[r0 : r0 + rows, axes] = src
        if scalar:
            return out[0][0], out[1][0], out[2][0], out[3][0]
        return out[0], out[1], out[2], out[3]

    def _evaluate(self, tt: NDArray[np.float64], axes: slice) -> State:
        knots = self._knots[0][axes]
        tc = tt[:, None]
        k = np.broadcast_to(tc >= 0.0, (len(tt), knots.shape[0])).astype(np.intp)
        for m in range(1, 8):  # piece index: the number of knots at or before t (0: before the start)
            k += tc >= knots[None, :, m]
        first = 9 * (axes.start or 0)
        k += np.arange(first, first + 9 * knots.shape[0], 9)[None, :]
        table = self._table  # flat (n_axes * 9) tables: index = 9 * axis + piece
        h = tc - table[0].take(k)
        jk, ak, vk = table[4].take(k), table[3].take(k), table[2].take(k)
        acc = ak + jk * h
        vel = vk + h * (ak + jk * h / 2)
        pos = table[1].take(k) + h * (vk + h * (ak / 2 + jk * h / 6))
        return pos, vel, acc, jk


class _OneAxis(SoftMotion):
    """A one-axis :class:`SoftMotion` from the float planner, its arrays built when first read.

    A single planning call then costs no array construction at all; every attribute and method of
    :class:`SoftMotion` works as for the array path's result.
    """

    _floats: tuple[float, tuple, tuple, float, float]

    def __init__(self, start: float, durations: tuple, jerks: tuple, v0: float, a0: float) -> None:
        object.__setattr__(self, "_floats", (start, durations, jerks, v0, a0))

    @cached_property
    def _arrays(self) -> tuple[NDArray[np.float64], ...]:
        start, durations, jerks, v0, a0 = self._floats
        return np.array([start]), np.array([durations]), np.array([jerks]), np.array([v0]), np.array([a0])

    start = property(lambda self: self._arrays[0])  # type: ignore[assignment]
    segment_durations = property(lambda self: self._arrays[1])  # type: ignore[assignment]
    segment_jerks = property(lambda self: self._arrays[2])  # type: ignore[assignment]
    v0 = property(lambda self: self._arrays[3])  # type: ignore[assignment]
    a0 = property(lambda self: self._arrays[4])  # type: ignore[assignment]

    @property
    def n_axes(self) -> int:
        return 1


def _axes(name: str, value: ArrayLike, n: int | None = None) -> NDArray[np.float64]:
    if isinstance(value, (int, float)) and not isinstance(value, bool):  # the common scalar case, quickly
        if not math.isfinite(value):
            raise TrajectoryError(f"{name} must be finite, got {[float(value)]}")
        return np.full(1 if n is None else n, float(value))
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"{name} must be a number or an array of numbers, got {value!r}") from exc
    if arr.ndim != 1:
        raise TrajectoryError(f"{name} must be a scalar or a 1-D array of axes, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise TrajectoryError(f"{name} must be finite, got {arr.tolist()}")
    if n is not None and arr.shape[0] not in (1, n):
        raise TrajectoryError(f"{name} has {arr.shape[0]} axes, expected {n}")
    return arr if n is None else np.broadcast_to(arr, (n,)).copy()


def _check_boundary(v0, a0, vf, af, j, a, v) -> None:
    def where(i: int) -> str:
        return f"[{i}]" if len(v) > 1 else ""

    for name, value, limit, lname in (
        ("v0", v0, v, "vmax"),
        ("vf", vf, v, "vmax"),
        ("a0", a0, a, "amax"),
        ("af", af, a, "amax"),
    ):
        bad = np.flatnonzero(np.abs(value) > limit * (1 + LIMIT_SLACK))
        if bad.size:
            i = bad[0]
            raise TrajectoryError(f"{name}{where(i)}={value[i]:g} is outside the limit {lname}{where(i)}={limit[i]:g}")
    # A start state whose velocity overshoots V before the acceleration can be brought to zero.
    overshoot = np.abs(v0 + a0 * np.abs(a0) / (2 * j)) > v * (1 + LIMIT_SLACK)
    if np.any(overshoot):
        i = np.flatnonzero(overshoot)[0]
        raise TrajectoryError(
            f"start state v0{where(i)}={v0[i]:g}, a0{where(i)}={a0[i]:g} exceeds vmax={v[i]:g} before jmax={j[i]:g} "
            "can bring the acceleration to zero"
        )
    undershoot = np.abs(vf - af * np.abs(af) / (2 * j)) > v * (1 + LIMIT_SLACK)
    if np.any(undershoot):
        i = np.flatnonzero(undershoot)[0]
        raise TrajectoryError(
            f"target state vf{where(i)}={vf[i]:g}, af{where(i)}={af[i]:g} cannot be reached without exceeding "
            f"vmax={v[i]:g} at jmax={j[i]:g}"
        )


def soft_motion(
    start: ArrayLike,
    goal: ArrayLike,
    *,
    jmax: ArrayLike,
    amax: ArrayLike,
    vmax: ArrayLike,
    v0: ArrayLike = 0.0,
    a0: ArrayLike = 0.0,
    vf: ArrayLike = 0.0,
    af: ArrayLike = 0.0,
    duration: float | None = None,
    synchronize: bool = True,
) -> SoftMotion:
    """Plan a jerk-bounded 7-segment motion from ``start`` to ``goal``.

    Args:
        start, goal: positions per axis (scalars or arrays of n axes) [unit].
        jmax, amax, vmax: jerk [unit/s^3], acceleration [unit/s^2] and
            velocity [unit/s] bounds per axis, positive and finite.
        v0, a0, vf, af: boundary velocity and acceleration per axis, inside the bounds.
        duration: arrive at this time [s] instead of the time-optimal one; it
            must not be shorter than the minimum.
        synchronize: all axes arrive together (True) or each as fast as it can (False).

    Raises:
        TrajectoryError: bad shapes or values, a boundary state outside the
            bounds, a duration shorter than the minimum, or a synchronisation
            that no profile of this planner achieves.
    """
    return _finite(_plan(start, goal, jmax, amax, vmax, v0, a0, vf, af, duration, synchronize))


def _finite(motion: SoftMotion) -> SoftMotion:
    """The motion, if its segment durations and jerks are finite numbers (else the inputs overflowed)."""
    durations = motion._floats[1] if isinstance(motion, _OneAxis) else motion.segment_durations
    if math.isfinite(sum(durations) if isinstance(motion, _OneAxis) else float(np.sum(durations))) and (
        isinstance(motion, _OneAxis) or np.all(np.isfinite(motion.segment_jerks))
    ):
        return motion
    bad = np.flatnonzero(~np.all(np.isfinite(np.atleast_2d(durations)), axis=1))
    axis = int(bad[0]) if bad.size else 0
    shown = np.atleast_2d(durations)[axis].tolist()
    raise TrajectoryError(f"the profile of axis {axis} is not finite (segment durations {shown} s): the start, "
                          "goal and limits are too far apart in magnitude for double precision")  # fmt: skip


def _plan(start, goal, jmax, amax, vmax, v0, a0, vf, af, duration, synchronize) -> SoftMotion:  # type: ignore[no-untyped-def]
    """:func:`soft_motion` before its result is checked."""
    if duration is None or type(duration) in (float, int):
        fast = _one_axis(start, goal, jmax, amax, vmax, v0, a0, vf, af, duration)
        if fast is not None:
            return fast
    p0, p1 = _axes("start", start), _axes("goal", goal)
    if p0.shape[0] != p1.shape[0] and 1 not in (p0.shape[0], p1.shape[0]):
        raise TrajectoryError(f"start has {p0.shape[0]} axes but goal has {p1.shape[0]}")
    n = max(p0.shape[0], p1.shape[0])  # the positions say how many axes there are
    p0, p1 = _axes("start", p0, n), _axes("goal", p1, n)
    bounds = {}
    for name, value in (("jmax", jmax), ("amax", amax), ("vmax", vmax)):
        arr = _axes(name, value, n)
        if np.any(arr <= 0):
            raise TrajectoryError(f"{name} must be positive, got {arr.tolist()}")
        bounds[name] = arr
    j, a, v = bounds["jmax"], bounds["amax"], bounds["vmax"]
    s0, sa0, sf, saf = (_axes(name, x, n) for name, x in (("v0", v0), ("a0", a0), ("vf", vf), ("af", af)))
    _check_boundary(s0, sa0, sf, saf, j, a, v)
    if duration is not None and not (np.isfinite(duration) and duration >= 0):
        raise TrajectoryError(f"duration must be a non-negative finite time, got {duration!r} s")
    rest = not (np.any(s0) or np.any(sa0) or np.any(sf) or np.any(saf))
    with np.errstate(over="ignore"):
        delta = p1 - p0
    overflow = np.flatnonzero(~np.isfinite(delta))
    if overflow.size:
        i = overflow[0]
        raise TrajectoryError(f"goal - start overflows for axis {i}: {p1[i]:g} - {p0[i]:g} is not a finite number")
    if rest:
        seg = rest_to_rest_segments(np.abs(delta), j, a, v)
        jerks = np.sign(delta)[:, None] * j[:, None] * PATTERN
        optimal = seg.sum(axis=1)
    else:
        seg, jerks, optimal = jerk_limited.time_optimal(p0, s0, sa0, p1, sf, saf, j, a, v)
        missing = np.flatnonzero(~np.isfinite(optimal))
        if missing.size:
            raise TrajectoryError(f"no jerk-limited profile found for axis {missing[0]}")
    target = float(np.max(optimal)) if synchronize else None
    if duration is not None:
        shortest = float(np.max(optimal))
        if duration < shortest * (1 - 1e-12):
            raise TrajectoryError(f"duration {duration:g} s is shorter than the minimum {shortest:.10g} s")
        target = max(float(duration), shortest)
    if target is None or (n == 1 and target - optimal[0] <= 1e-12 * target):
        return SoftMotion(p0, seg, jerks, s0, sa0)  # independent axes, or one axis at its own pace
    if rest:
        line = _straight_line(delta, j, a, v, target)
        if line is not None:
            return SoftMotion(p0, line[0], line[1], s0, sa0)
    out_t, out_j = seg.copy(), jerks.copy()
    for i in range(n):
        if target - optimal[i] <= 1e-12 * target:
            continue  # this axis sets the pace: its time-optimal profile stays
        found = fixed_duration(p0[i], s0[i], sa0[i], p1[i], sf[i], saf[i], j[i], a[i], v[i], target, optimal[i])
        if found is None:
            raise TrajectoryError(
                f"cannot synchronise axis {i} to {target:.6g} s (its time-optimal duration is {optimal[i]:.6g} s); "
                "plan with synchronize=False"
            )
        out_t[i], out_j[i] = found
    return SoftMotion(p0, out_t, out_j, s0, sa0)


FLOAT_RANGE = (1e-100, 1e100)
"""Limits the float path plans. Its time-optimal solves work in units where the bounds are near 1 (as the
array path's do), but its rest-to-rest closed form and boundary checks take the limits as they are: others
(1e-300 rad/s^3, say) go to the array path."""


def _one_axis(start, goal, jmax, amax, vmax, v0, a0, vf, af, duration) -> SoftMotion | None:
    """One axis given as plain numbers, planned on floats; None hands the call to the array path.

    Any argument that is not a finite real number, or a problem the checks of :func:`soft_motion`
    would refuse, goes to the array path, which raises its error.
    """
    real = _REAL
    if not (
        type(start) in real and type(goal) in real and type(jmax) in real and type(amax) in real
        and type(vmax) in real and type(v0) in real and type(a0) in real and type(vf) in real and type(af) in real
    ):  # fmt: skip
        return None
    p0, p1, j, a, v = float(start), float(goal), float(jmax), float(amax), float(vmax)
    s0, sa0, sf, saf = float(v0), float(a0), float(vf), float(af)
    if not math.isfinite(p0 + p1 + j + a + v + s0 + sa0 + sf + saf):  # NaN or inf anywhere (or overflow)
        return None
    if not (FLOAT_RANGE[0] < j < FLOAT_RANGE[1] and FLOAT_RANGE[0] < a < FLOAT_RANGE[1]
            and FLOAT_RANGE[0] < v < FLOAT_RANGE[1]):  # fmt: skip
        return None  # non-positive limits are refused there; extreme ones would underflow j * j here
    vs, as_ = v * (1 + LIMIT_SLACK), a * (1 + LIMIT_SLACK)
    if abs(s0) > vs or abs(sf) > vs or abs(sa0) > as_ or abs(saf) > as_:
        return None
    if abs(s0 + sa0 * abs(sa0) / (2 * j)) > vs or abs(sf - saf * abs(saf) / (2 * j)) > vs:
        return None
    delta = p1 - p0
    if not math.isfinite(delta):
        return None
    if not (s0 or sa0 or sf or saf):
        seg = one_axis.rest_to_rest(abs(delta), j, a, v)
        sign = 1.0 if delta > 0 else (-1.0 if delta < 0 else 0.0)
    else:
        found = planner.time_optimal(p0, s0, sa0, p1, sf, saf, j, a, v)
        if found is None:
            return None
        seg, sign, _ = found
    sj = sign * j
    zero = sj * 0.0
    jerks = (sj, zero, -sj, zero, -sj, zero, sj)  # sign j PATTERN, as the array path multiplies it
    if duration is not None:
        optimal = 0.0
        for x in seg:  # as NumPy sums a row of seven
            optimal += x
        if not (math.isfinite(duration) and duration >= 0) or duration < optimal * (1 - 1e-12):
            return None
        target = max(float(duration), optimal)
        if target - optimal > 1e-12 * target:
            return None  # a longer duration: the array path's fixed-duration search
    return _OneAxis(p0, tuple(seg), jerks, s0, sa0)


def _straight_line(delta, j, a, v, target):
    """Shared intervals on the straight line from start to goal, arriving at ``target``; None if slower."""
    n = len(delta)
    moving = np.abs(delta) > 0
    if not np.any(moving):
        return np.zeros((n, 7)), np.zeros((n, 7))
    mag = np.abs(delta[moving])
    js, as_, vs = (float(np.min(lim[moving] / mag)) for lim in (j, a, v))
    seg = rest_to_rest_segments(1.0, js, as_, vs)
    fastest = float(seg.sum())
    if fastest > target * (1 + 1e-12):
        return None
    if target - fastest > 1e-12 * target:
        found = fixed_duration(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, js, as_, vs, target, fastest)
        if found is None:
            return None
        seg, signs = found[0], found[1] / js
    else:
        signs = PATTERN
    durations = np.broadcast_to(seg, (n, 7)).copy()
    jerks = delta[:, None] * (js * np.asarray(signs))[None, :]
    return durations, jerks
