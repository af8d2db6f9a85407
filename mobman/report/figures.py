"""Figures of a study (matplotlib, Agg backend): the paper's Figures 2-7 and more.

Each function returns a matplotlib Figure built without pyplot (no global
state, any backend); :func:`figure_files` renders it to PNG and SVG bytes so
that the caller writes every output whole or not at all. In a notebook,
``display(fig)`` shows one.

A figure is written as PNG; SVG too on request (``--svg``: :data:`mobman.report.drawing.WITH_SVG`), since drawing
the SVG costs about as much again as the PNG.
"""

from __future__ import annotations

import contextlib
import io
import re
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from mobman.dynamics.inverse import TorqueResult
from mobman.report.drawing import FORMATS
from mobman.robot.units import units_of

LABELS = {"soft_motion": "soft motion", "poly7": "7th-order polynomial"}
_DERIVATIVES = (("position", "q"), ("velocity", "q_dot"), ("acceleration", "q_ddot"), ("jerk", "joint_jerk"))
_STYLES = ("-", "--", "-.", ":")


def joint_trajectory_figure(
    result: TorqueResult, title: str, names: Sequence[str] | None = None, kinds: Sequence[str] | None = None
) -> Figure:
    """Position, velocity, acceleration and jerk of every arm joint against time (Figures 2, 3).

    ``names``: legend labels (default "joint 1", ...); ``kinds``: "revolute" or "prismatic" per
    joint (default revolute). Revolute and prismatic joints get their own column of axes, each with
    its units; legends sit beside the axes, never over the curves.
    """
    m = result.motion
    n_arm = m.joint_jerk.shape[1]
    names = list(names) if names is not None else [f"joint {j + 1}" for j in range(n_arm)]
    kinds = list(kinds) if kinds is not None else ["revolute"] * n_arm
    groups = [k for k in ("revolute", "continuous", "prismatic") if k in kinds]
    fig = Figure(figsize=(7 if len(groups) == 1 else 12, 8), layout="constrained")
    axes = fig.subplots(4, len(groups), sharex=True, squeeze=False)
    for col, kind in enumerate(groups):
        members = [j for j in range(n_arm) if kinds[j] == kind]
        for row, (name, attr) in enumerate(_DERIVATIVES):
            ax = axes[row, col]
            values = getattr(m, attr)
            values = values if attr == "joint_jerk" else values[:, 3:]
            for i, j in enumerate(members):
                ax.plot(m.t, values[:, j], label=names[j], linestyle=_STYLES[i % len(_STYLES)])
            ax.set_ylabel(f"{name} [{_tex(getattr(units_of(kind), name))}]")
            ax.grid(True, alpha=0.3)
        axes[0, col].set_title(f"{kind} joints")
        legend_beside(axes[0, col], len(members))
        axes[-1, col].set_xlabel("time [s]")
    fig.suptitle(title)
    return fig


def _tex(unit: str) -> str:
    """A unit as matplotlib's mathtext writes its powers: "rad/s^2" -> "rad/s$^2$"."""
    return re.sub(r"\^(\d+)", r"$^\1$", unit)


def legend_beside(ax, n: int) -> None:  # type: ignore[no-untyped-def]
    """A legend to the right of the axes, outside them, so that it covers no curve."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small" if n < 8 else "x-small", borderaxespad=0)


def torque_comparison_figure(results: Mapping[str, TorqueResult], column: int, title: str) -> Figure:
    """One actuator's torque for each trajectory against time (Figures 4-7)."""
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    for name, res in results.items():
        ax.plot(res.motion.t, res.tau[:, column], label=LABELS.get(name, name))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torque [N m]")
    ax.grid(True, alpha=0.3)
    legend_beside(ax, len(results))
    ax.set_title(title)
    return fig


def platform_path_figure(results: Mapping[str, TorqueResult], l_G: float) -> Figure:
    """Paths of F, G and the end effector in the plane, with heading arrows, one panel per platform motion."""
    fig = Figure(figsize=(6 * len(results), 5), layout="constrained")
    axes = fig.subplots(1, len(results), squeeze=False)
    for ax, (name, res) in zip(axes[0], results.items()):
        q = res.motion.q
        heading = np.stack([np.cos(q[:, 2]), np.sin(q[:, 2])], -1)
        g = q[:, :2] - l_G * heading
        ax.plot(q[:, 0], q[:, 1], label="F (arm mount)")
        ax.plot(g[:, 0], g[:, 1], label="G (axle centre)")
        ax.plot(res.end_effector[:, 0], res.end_effector[:, 1], label="end effector")
        step = max(len(q) // 12, 1)
        ax.quiver(
            g[::step, 0],
            g[::step, 1],
            heading[::step, 0],
            heading[::step, 1],
            angles="xy",
            scale_units="xy",
            scale=8,
            width=0.004,
            color="k",
            label="heading",
        )
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(True, alpha=0.3)
        ax.set_title(f"{name} platform motion")
        ax.legend(loc="best", fontsize="small")
    return fig


def residual_figure(results: Mapping[str, TorqueResult]) -> Figure:
    """The no-slip residual A(q) q_dot of Eq. (11) against time, one panel per platform motion."""
    fig = Figure(figsize=(6 * len(results), 4), layout="constrained")
    axes = fig.subplots(1, len(results), squeeze=False)
    for ax, (name, res) in zip(axes[0], results.items()):
        ax.plot(res.motion.t, res.residual)
        peak, at = res.max_residual
        ax.set_title(f"{name}: max |residual| {peak:.3g} m/s at t={at:.2f} s")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("A(q) q_dot [m/s]")
        ax.grid(True, alpha=0.3)
    return fig


FIGURE_WORKERS = None
"""Processes that draw a report's figures by default: None, one per core. Measured by
benchmarks/end_to_end.py on the idle 2-core machine: the paper's 16 files take 1.18 s in two
workers against 1.97 s in-process (under heavy load from other work, two workers did not pay)."""
_PENDING: dict[str, Figure] = {}  # figures a forked renderer draws (inherited, never pickled)


def _render(name: str, kinds: tuple[str, ...]) -> tuple[str, dict[str, bytes]]:
    return name, figure_files(_PENDING[name], kinds)


@contextlib.contextmanager
def rendering(
    figs: Mapping[str, Figure], workers: int | None = None, kinds: tuple[str, ...] = FORMATS
) -> Iterator[Callable[[], dict[str, bytes]]]:
    """Draw ``{name}.{kind}`` of every figure, for each format of ``kinds``, in forked processes while the caller
    works on.

    ``with rendering(figs) as files: ...; out.update(files())``: drawing is most of the time a
    report takes, so up to ``workers`` processes (default: the cores) draw the figures, each
    once per format (its layout solved once), while this process goes on (recording the
    animation, say); ``files()`` waits for them. The workers are forked (they inherit the
    figures, nothing is pickled but the bytes back), ignore Ctrl-C, die with this process
    and are ended when the block is left, whatever happens. With one core or no fork, the
    figures are drawn here when ``files()`` is called.
    """
    import multiprocessing
    import os

    from mobman.workers import pool as workers_pool

    chosen = workers if workers is not None else FIGURE_WORKERS
    n = min(len(figs), chosen if chosen is not None else (os.cpu_count() or 1))
    if n <= 1 or "fork" not in multiprocessing.get_all_start_methods() or threading.active_count() > 1:
        # forking a process that runs other threads (a Dask client, say) could copy a held lock
        yield lambda: _collect((name, figure_files(fig, kinds)) for name, fig in figs.items())
        return
    _PENDING.clear()
    _PENDING.update(figs)
    try:
        with workers_pool(n) as pool:
            pending = pool.starmap_async(_render, [(name, kinds) for name in figs], chunksize=1)
            _PENDING.clear()  # the workers have their copies
            yield lambda: _collect(pending.get())
            pool.close()
    finally:
        _PENDING.clear()


def render_files(
    figs: Mapping[str, Figure], workers: int | None = None, kinds: tuple[str, ...] = FORMATS
) -> dict[str, bytes]:
    """``{name}.{kind}`` of every figure, for each format of ``kinds`` (see :func:`rendering`)."""
    with rendering(figs, workers, kinds) as files:
        return files()


def _collect(rendered: Iterable[tuple[str, dict[str, bytes]]]) -> dict[str, bytes]:
    out: dict[str, bytes] = {}
    for name, files in rendered:
        for fmt, content in files.items():
            out[f"{name}.{fmt}"] = content
    return out


_TICKS = threading.local()  # .cache: {(axis, view interval, axes box, dpi): its ticks} while a figure is drawn


def _remembered_ticks(update: Callable[[Any], list[Any]]) -> Callable[[Any], list[Any]]:
    """``Axis._update_ticks`` remembered while :func:`figure_files` draws a figure.

    The layout asks each axis for its ticks many times over (every spine's extent, each tick-label box,
    each pass) and so does the drawing, for the same view interval and axes box: the ticks and their
    labels are then the same (the locator sees the interval and the room, the formatter the locations),
    so they are computed once per interval, box and resolution. Outside :func:`figure_files` nothing
    is remembered.
    """

    def ticks(axis: Any) -> list[Any]:
        cache = getattr(_TICKS, "cache", None)
        if cache is None:
            return update(axis)
        figure = axis.get_figure(root=True)
        key = (id(axis), tuple(axis.get_view_interval()), tuple(axis.axes.bbox.bounds), figure.dpi)
        if key not in cache:
            cache[key] = (axis, update(axis))  # the axis kept with its ticks: its id stays its own
        return list(cache[key][1])

    return ticks


def _remember_ticks() -> None:
    from matplotlib.axis import Axis

    update = getattr(Axis, "_update_ticks", None)
    if update is not None and not getattr(update, "remembered", False):  # matplotlib's private method, if there
        remembered = _remembered_ticks(update)
        remembered.remembered = True  # type: ignore[attr-defined]
        Axis._update_ticks = remembered  # type: ignore[method-assign,attr-defined]


@contextlib.contextmanager
def _ticks_remembered() -> Iterator[None]:
    _remember_ticks()
    _TICKS.cache = {}
    try:
        yield
    finally:
        _TICKS.cache = None


_NO_DATE = {"png": None, "svg": {"Date": None}}  # a PNG from the Agg backend carries no date
DPI = 110  # the PNG's resolution [dots per inch]; the SVG is laid out at the same one


def figure_files(fig: Figure, kinds: tuple[str, ...] = FORMATS) -> dict[str, bytes]:
    """{"png": ...} of ``fig`` (and "svg" when ``kinds`` has it), the same bytes for the same figure (no date,
    fixed SVG ids).

    The figure's layout is solved once, at the PNG's resolution, by the PNG's renderer, and each format
    is then drawn once.
    (``savefig`` on a figure with a layout engine draws it twice per format, once with drawing
    disabled to run the layout: a third of the time, for the same bytes.)
    """
    import matplotlib
    from matplotlib.backend_bases import FigureCanvasBase
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    # The PNG's canvas from the start: the layout then measures the texts with the renderer that draws the PNG,
    # which keeps their sizes (matplotlib caches text metrics per renderer), so the PNG does not measure them again.
    if type(fig.canvas) is FigureCanvasBase:  # a figure built without pyplot (a GUI's canvas is left alone)
        FigureCanvasAgg(fig)
    out = {}
    # No random salt in the SVG's ids; no layout engine from the user's rc when the figure's is removed.
    with matplotlib.rc_context({"svg.hashsalt": "mobman", "figure.autolayout": False,
                                "figure.constrained_layout.use": False}), _ticks_remembered():  # fmt: skip
        engine = fig.get_layout_engine()
        if engine is not None:
            dpi = fig.dpi
            fig.dpi = DPI  # as savefig sets it before its layout pass
            try:
                engine.execute(fig)
            finally:
                fig.dpi = dpi
            fig.set_layout_engine(None)  # the positions stay; savefig now draws each format once
        for fmt in kinds:
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, dpi=DPI, metadata=_NO_DATE[fmt])
            out[fmt] = buf.getvalue()
    return out


def actuator_torques_figure(result: TorqueResult, names: Sequence[str], kinds: Sequence[str], title: str) -> Figure:
    """Every actuator's effort against time: wheels, revolute joints [N m] and prismatic joints [N] apart.

    ``kinds``: "wheel", "revolute" or "prismatic" per actuator.
    """
    groups = [(k, label) for k, label in _EFFORT_GROUPS if k in kinds]
    fig = Figure(figsize=(9, 2.6 * len(groups) + 1), layout="constrained")
    axes = fig.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    t = result.motion.t
    for ax, (kind, label) in zip(axes, groups):
        members = [k for k in range(len(names)) if kinds[k] == kind]
        for i, k in enumerate(members):
            ax.plot(t, result.tau[:, k], label=names[k], linestyle=_STYLES[(i // 10) % len(_STYLES)])
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        legend_beside(ax, len(members))
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return fig


_EFFORT_GROUPS = (
    ("wheel", "wheel torque [N m]"),
    ("revolute", "joint torque [N m]"),
    ("prismatic", "joint force [N]"),
)


def utilisation_figure(
    result: TorqueResult, names: Sequence[str], effort_limits: Sequence[float], speed_limits: Sequence[float],
    title: str,
) -> Figure:  # fmt: skip
    """Each actuator's |effort| and |speed| as a percentage of its URDF limit over time.

    Actuators of any size read on one page (a 180 N torso beside a 0.1 N m
    wrist); the 100 % line is the limit. Actuators without a limit are left out.
    """
    t = result.motion.t
    _, speeds = result.actuator_states()
    fig = Figure(figsize=(9, 6.5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, values, limits, what in ((axes[0], result.tau, effort_limits, "|effort|"), (axes[1], speeds,
                                     speed_limits, "|speed|")):  # fmt: skip
        for k, name in enumerate(names):
            if np.isfinite(limits[k]) and limits[k] > 0:
                ax.plot(t, 100.0 * np.abs(values[:, k]) / limits[k], label=name,
                        linestyle=_STYLES[(k // 10) % len(_STYLES)])  # fmt: skip
        ax.axhline(100.0, color="red", linewidth=1.0, label="limit")
        ax.set_ylabel(f"{what} [% of URDF limit]")
        ax.grid(True, alpha=0.3)
        legend_beside(ax, len(names))
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return fig
