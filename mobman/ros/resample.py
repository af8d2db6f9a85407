"""Logged samples to smooth trajectories: stamps checked, then a smoothing spline or Savitzky-Golay.

A logged signal is positions at the stamps of its messages. Before it is
smoothed, its stamps are checked (:func:`clean_stamps`): messages out of
order are sorted by stamp, repeated stamps keep their first message, and a
clock jump (the header stamps move against the bag's own receive times by
more than ``max_gap``) or a gap longer than ``max_gap`` between messages is
refused, naming the topic and the time.

Two smoothers, both differentiated exactly (never by finite differences):

- ``spline`` (default): scipy's penalised cubic smoothing spline
  (``make_smoothing_spline``) through the samples at their own stamps,
  minimising sum (y_i - f(t_i))^2 + lam * integral f''(t)^2 dt. ``lam``
  defaults to the value of generalised cross-validation (scipy's choice from
  the data itself: it follows the data's noise, not only its rate); a given
  ``lam`` has the cut-off frequency, where the spline passes half of a
  sine's amplitude, f_c = (lam h)^(-1/4) / (2 pi) for samples h apart. The
  summary states the choice and the RMS it removed from each signal.
  Acceleration is continuous, jerk piecewise constant.
- ``savgol``: the samples resampled onto the uniform grid (a cubic
  interpolating spline), then scipy's Savitzky-Golay filter of order 3 over a
  window of ``window`` seconds (default: 0.1 s, at least 7 samples, from the
  data rate), its derivatives 0 to 2 joined by quintic Hermite segments
  (:class:`mobman.ros.interpolation.PointTrajectory`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import TrajectoryError

Arr = NDArray[np.float64]
METHODS = ("spline", "savgol")
DEFAULT_MAX_GAP = 0.5
"""Longest interval between two messages of a topic that is bridged [s]; longer is refused."""
DEFAULT_WINDOW = 0.1
"""Default Savitzky-Golay window [s] (rounded up to an odd number of samples, at least 7)."""
SAVGOL_ORDER = 3
PAD = 0.25
"""Where a signal's samples end within this much [s] of the grid's end, they are continued for this long by the
cubic least-squares fit of their last PAD seconds (as Savitzky-Golay's ``interp`` ends do): the smoothing
spline's natural end condition, zero acceleration, then falls outside the grid instead of on its end."""


def padded(t: Arr, y: Arr, start: float, end: float) -> tuple[Arr, Arr]:
    """``t``, ``y`` continued beyond ``start`` and ``end`` by :data:`PAD` [s] where they stop short of that."""
    h = float(np.median(np.diff(t)))
    parts_t, parts_y = [t], [y]
    for side in (-1, 1):
        edge = t[0] if side < 0 else t[-1]
        reach = (start - PAD) if side < 0 else (end + PAD)
        if (reach - edge) * side <= 0:
            continue
        near = np.abs(t - edge) <= PAD
        if near.sum() < 8:
            near = np.zeros(t.size, bool)
            near[slice(0, 8) if side < 0 else slice(-8, None)] = True
        fit = np.polynomial.Polynomial.fit(t[near], y[near], 3)
        extra = edge + side * h * np.arange(1, int(np.ceil(abs(reach - edge) / h)) + 1)
        extra = extra[::-1] if side < 0 else extra
        if side < 0:
            parts_t.insert(0, extra)
            parts_y.insert(0, fit(extra))
        else:
            parts_t.append(extra)
            parts_y.append(fit(extra))
    return np.concatenate(parts_t), np.concatenate(parts_y)


@dataclass(frozen=True)
class Smoothing:
    """How logged positions are smoothed and differentiated.

    Attributes:
        method: "spline" or "savgol".
        lam: the spline's penalty [unit^2 s^3]; None: chosen by generalised cross-validation.
        window: the Savitzky-Golay window [s]; None: :data:`DEFAULT_WINDOW`.
    """

    method: str = "spline"
    lam: float | None = None
    window: float | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise TrajectoryError(f"smoothing method must be one of {', '.join(METHODS)}, got {self.method!r}")
        for name in ("lam", "window"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise TrajectoryError(f"smoothing {name} must be positive, got {value}")


def paired_smoothing(
    method: str,
    lam: float | None,
    window: float | None,
    names: tuple[str, str, str] = ("--smoothing", "--lam", "--window"),
) -> Smoothing:
    """A :class:`Smoothing` whose options belong to its method: a window with the spline, or a penalty with
    Savitzky-Golay, would be ignored, so each is refused naming the option (``names``: method, lam, window;
    options as ``--smoothing``, scenario keys as ``source.smoothing``)."""
    smoothing = Smoothing(method, lam, window)
    savgol = f"{names[0]} savgol" if names[0].startswith("--") else f'{names[0]} = "savgol"'
    if window is not None and method != "savgol":
        raise TrajectoryError(f"{names[2]} {window:g} is the Savitzky-Golay window, which {method!r} smoothing does "
                              f"not use: add {savgol} (the spline's smoothing is {names[1]})")  # fmt: skip
    if lam is not None and method == "savgol":
        raise TrajectoryError(f"{names[1]} {lam:g} is the smoothing spline's penalty, which 'savgol' smoothing does "
                              f"not use: give {names[2]} for its window, or drop {savgol}")  # fmt: skip
    return smoothing


@dataclass(frozen=True)
class Stamps:
    """A topic's checked stamps: ``order`` indexes its messages in time order, repeats dropped.

    ``notes``: one line for each thing that was handled (sorted, repeats dropped, bridged gaps).
    """

    t: Arr
    order: NDArray[np.int64]
    notes: tuple[str, ...]


def clean_stamps(topic: str, stamps: ArrayLike, received: ArrayLike, max_gap: float = DEFAULT_MAX_GAP) -> Stamps:
    """Check a topic's header stamps [s] against the bag's receive times [s], message by message.

    Refused (:class:`TrajectoryError` naming the topic and the time): a non-finite stamp; a clock jump,
    where stamp - receive time changes by more than ``max_gap`` from one message to the next (a simulation
    clock reset, a machine whose clock was set). Gaps are checked in the window (:func:`check_gaps`).
    """
    s = np.asarray(stamps, dtype=float)
    r = np.asarray(received, dtype=float)
    if s.size == 0:
        raise TrajectoryError(f"{topic}: no messages")
    bad = np.flatnonzero(~np.isfinite(s))
    if bad.size:
        raise TrajectoryError(f"{topic}: message {bad[0]} has a stamp that is not a number")
    lag = s - r
    jumps = np.flatnonzero(np.abs(np.diff(lag)) > max_gap)
    if jumps.size:
        i = int(jumps[0]) + 1
        size = lag[i] - lag[i - 1]
        raise TrajectoryError(
            f"{topic}: the clock jumps {'forward' if size > 0 else 'back'} {abs(size):.6g} s at stamp t={s[i]:.9g} s "
            f"(bag time {r[i]:.9g} s): the stamps and the recording's clock disagree; cut the bag before or after it "
            "(ros2 bag convert)"
        )
    notes = []
    order = np.argsort(s, kind="stable")
    back = int(np.count_nonzero(np.diff(s) < 0))
    if back:
        first = float(s[1:][np.diff(s) < 0][0])
        notes.append(f"{topic}: {back} message(s) arrived out of order (first stamp t={first:.6g} s): sorted by stamp")
    st = s[order]
    repeat = np.concatenate([[False], np.diff(st) == 0])
    if repeat.any():
        notes.append(
            f"{topic}: {int(repeat.sum())} repeated stamp(s) (first t={st[repeat][0]:.6g} s): the first message kept"
        )
    order, st = order[~repeat], st[~repeat]
    return Stamps(st, order.astype(np.int64), tuple(notes))


def check_gaps(topic: str, t: Arr, start: float, end: float, max_gap: float = DEFAULT_MAX_GAP) -> list[str]:
    """Notes of the gaps between stamps ``t`` [s] that meet the window [start, end] [s] (more than 3 periods:
    bridged by the smoothing); a gap longer than ``max_gap`` there is a :class:`TrajectoryError`."""
    if t.size < 2:
        return []
    steps = np.diff(t)
    period = float(np.median(steps))
    inside = (t[1:] > start) & (t[:-1] < end)
    steps = np.where(inside, steps, 0.0)
    i = int(np.argmax(steps))
    if steps[i] > max_gap:
        raise TrajectoryError(
            f"{topic}: no message for {steps[i]:.6g} s after t={t[i]:.9g} s (longest gap allowed {max_gap:g} s, "
            "--max-gap): choose a window before or after it (--start, --end)"
        )
    long = steps > 3 * period
    if not long.any():
        return []
    return [f"{topic}: {int(long.sum())} gap(s) of more than 3 periods bridged by the smoothing "
            f"(longest {steps[i]:.4g} s after t={t[i]:.6g} s)"]  # fmt: skip


def cutoff_frequency(lam: float, h: float) -> float:
    """The smoothing spline's half-amplitude frequency [Hz] for penalty ``lam`` and sample spacing ``h`` [s]."""
    return (lam * h) ** -0.25 / (2 * math.pi)


def window_samples(window: float | None, h: float) -> int:
    """The Savitzky-Golay window in samples: ``window`` [s] (default 0.1 s) over steps ``h``, odd, at least 7."""
    n = int(math.ceil((DEFAULT_WINDOW if window is None else window) / h))
    n = max(n, 7)
    return n + 1 - n % 2


class SmoothSignal:
    """One logged signal as a smooth trajectory of one axis (``at(t)`` like every joint trajectory).

    Args:
        t: strictly increasing stamps [s]; y: the values there.
        grid: the uniform grid [s] of the motion (the Savitzky-Golay filter works on it).
        smoothing: the method and its parameters.
    """

    def __init__(self, t: Arr, y: Arr, grid: Arr, smoothing: Smoothing, source: str = "signal") -> None:
        from scipy.interpolate import CubicSpline, make_smoothing_spline

        if len(t) < 8:
            raise TrajectoryError(f"{source}: {len(t)} samples in the time window; smoothing needs at least 8")
        bad = np.flatnonzero(~np.isfinite(y))
        if bad.size:
            i = int(bad[0])
            raise TrajectoryError(
                f"{source}: the sample at t={t[i]:.6g} s is {y[i]} ({bad.size} of {len(y)} samples are not finite)"
            )
        t, y = padded(t, y, float(grid[0]), float(grid[-1]))
        self.t0, self.tf = float(t[0]), float(t[-1])
        h = float(np.median(np.diff(t)))
        self.description: str
        if smoothing.method == "spline":
            self.spline = make_smoothing_spline(t, y, lam=smoothing.lam)
            rms = float(np.sqrt(np.mean((self.spline(t) - y) ** 2)))  # over the padding too: it is fitted
            if smoothing.lam is None:
                self.description = f"lam by cross-validation, removes RMS {rms:.3g}"
            else:
                cut = cutoff_frequency(smoothing.lam, h)
                self.description = f"lam {smoothing.lam:.3g} (cut-off {cut:.3g} Hz), removes RMS {rms:.3g}"
            self.derivatives = [self.spline.derivative(k) for k in (1, 2, 3)]
            self.points = None
        else:
            from scipy.signal import savgol_filter

            from mobman.ros.interpolation import PointTrajectory

            step = float(grid[1] - grid[0])
            inside = grid[(grid >= t[0]) & (grid <= t[-1])]
            n = window_samples(smoothing.window, step)
            if len(inside) < n:
                raise TrajectoryError(f"{source}: {len(inside)} grid samples, fewer than the window's {n}")
            resampled = CubicSpline(t, y)(inside)
            p, v, a = (savgol_filter(resampled, n, SAVGOL_ORDER, deriv=d, delta=step, mode="interp") for d in (0, 1, 2))
            self.points = PointTrajectory(inside, p, v, a, source)
            self.t0, self.tf = float(inside[0]), float(inside[-1])
            self.description = f"window {n} samples ({n * step:.3g} s), order {SAVGOL_ORDER}"

    def at(self, t: ArrayLike) -> tuple[Arr, ...]:
        """Value, first, second and third derivative at ``t`` [s], each (len(t), 1); out of span: zero jerk."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        if self.points is not None:
            return self.points.at(tt)
        tc = np.clip(tt, self.t0, self.tf)
        p, v, a, j = self.spline(tc), *(d(tc) for d in self.derivatives)
        dt = tt - tc
        p = p + dt * (v + dt * a / 2)
        v = v + dt * a
        j = np.where(dt != 0, 0.0, j)
        return tuple(np.asarray(x, dtype=float)[:, None] for x in (p, v, a, j))
