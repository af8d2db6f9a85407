"""Figures of a study (matplotlib, Agg backend): the paper's Figures 2-7 and more.

Each function returns a matplotlib Figure built without pyplot (no global
state, any backend); :func:`figure_files` renders it to PNG and SVG bytes so
that the caller writes every output whole or not at all. In a notebook,
``display(fig)`` shows one.
"""

from __future__ import annotations

import io
from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure

from mobman.dynamics import TorqueResult

LABELS = {"soft_motion": "soft motion", "poly7": "7th-order polynomial"}
_DERIVATIVES = (
    ("position", "rad", "q"),
    ("velocity", "rad/s", "q_dot"),
    ("acceleration", "rad/s$^2$", "q_ddot"),
    ("jerk", "rad/s$^3$", "joint_jerk"),
)


def joint_trajectory_figure(result: TorqueResult, title: str) -> Figure:
    """Position, velocity, acceleration and jerk of every arm joint against time (Figures 2, 3)."""
    m = result.motion
    n_arm = m.joint_jerk.shape[1]
    fig = Figure(figsize=(7, 8), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    for ax, (name, unit, attr) in zip(axes, _DERIVATIVES):
        values = getattr(m, attr)
        values = values if attr == "joint_jerk" else values[:, 3:]
        for j in range(n_arm):
            ax.plot(m.t, values[:, j], label=f"joint {j + 1}", linestyle="-" if j == 0 else "--")
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return fig


def torque_comparison_figure(results: Mapping[str, TorqueResult], column: int, title: str) -> Figure:
    """One actuator's torque for each trajectory against time (Figures 4-7)."""
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    for name, res in results.items():
        ax.plot(res.motion.t, res.tau[:, column], label=LABELS.get(name, name))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torque [N m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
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


def figure_files(fig: Figure) -> dict[str, bytes]:
    """{"png": ..., "svg": ...} of ``fig``."""
    out = {}
    for fmt in ("png", "svg"):
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=110)
        out[fmt] = buf.getvalue()
    return out


def actuator_torques_figure(result: TorqueResult, names: tuple[str, ...], title: str) -> Figure:
    """Every actuator's torque against time: the wheels above, the other joints below."""
    fig = Figure(figsize=(8, 7), layout="constrained")
    wheels, arm = fig.subplots(2, 1, sharex=True)
    t = result.motion.t
    for k, name in enumerate(names):
        (wheels if k < 2 else arm).plot(t, result.tau[:, k], label=name)
    wheels.set_ylabel("wheel torque [N m]")
    arm.set_ylabel("joint effort [N m or N]")
    arm.set_xlabel("time [s]")
    for ax in (wheels, arm):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="x-small", ncol=2)
    fig.suptitle(title)
    return fig
