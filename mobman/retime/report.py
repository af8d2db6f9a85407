"""What ``mobman retime`` writes: the retimed motion's result files, a summary and two figures.

:func:`retime_files` returns {file name: content}; the caller writes them
all at once. ``result.csv``, the standard figures and ``animation.html`` are
those of ``mobman torques`` (:func:`mobman.report.pages.scenario_files`) for the
retimed motion; ``phase_plane`` shows s' against s with the limit curves and
the chosen law; ``torque_limits`` each actuator's effort against its limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from mobman.analysis.limits import check_limits, limits_table
from mobman.dynamics.inverse import TorqueResult
from mobman.files.scenario import Scenario
from mobman.report.pages import scenario_files
from mobman.retime.optimal import Retiming, retime
from mobman.retime.path import GeometricPath
from mobman.retime.reachability import RetimeError
from mobman.retime.scaling import UniformScaling, scale_uniformly, smoothness


@dataclass(frozen=True)
class RetimeRun:
    """One ``mobman retime`` run.

    Attributes:
        scenario: the scenario whose motion is the path.
        optimal: the time-optimal law, rest to rest.
        scaling: the jerk-bounded uniform scaling (None unless asked for).
        optimal_same_ends: the time-optimal law with the scaled motion's boundary speeds (s' = k), None
            unless ``scaling`` is given: the fair comparison.
        grid: grid points; margin: factor on the URDF limits.
    """

    scenario: Scenario
    optimal: Retiming
    scaling: UniformScaling | None
    optimal_same_ends: Retiming | None
    grid: int
    margin: float

    @property
    def written(self) -> TorqueResult:
        """The motion written to result.csv: the scaled one with ``--jerk-bounded``, else the time-optimal one."""
        return self.optimal.result if self.scaling is None else self.scaling.result


def run_retime(
    scenario: Scenario,
    *,
    grid: int = 1000,
    margin: float = 1.0,
    jerk_bounded: bool = False,
    max_samples: int | None = None,
) -> RetimeRun:
    """Retime a scenario's motion (and scale it uniformly with ``jerk_bounded``), sampled at its own step.

    ``max_samples``: the most samples of a retimed motion (default :data:`mobman.motion.MAX_SAMPLES`).
    """
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    dt = float(scenario.t[1] - scenario.t[0])
    optimal = retime(robot, path, grid=grid, margin=margin, dt=dt, max_samples=max_samples)
    if not jerk_bounded:
        return RetimeRun(scenario, optimal, None, None, grid, margin)
    scaling = scale_uniformly(robot, path, grid=grid, margin=margin, dt=dt, max_samples=max_samples)
    # The scaled motion starts and ends at s' = k, which may put a limit at its bound there; the grid's
    # checks between points can make that speed just infeasible for the time-optimal law. The comparison
    # then starts the least below k that is feasible (at most 1 % below), or is left out.
    same = None
    for below in BOUNDARY_MARGINS:
        ends = scaling.k * (1.0 - below)
        try:
            same = retime(robot, path, grid=grid, margin=margin, dt=dt, start_speed=ends, end_speed=ends,
                          max_samples=max_samples)  # fmt: skip
            break
        except RetimeError:
            continue
    return RetimeRun(scenario, optimal, scaling, same, grid, margin)


BOUNDARY_MARGINS = (0.0, 1e-6, 1e-4, 1e-3, 1e-2)
"""How far below k the jerk-bounded comparison's boundary speeds may be, tried in turn."""


def summary_text(run: RetimeRun) -> str:
    """Durations, which actuator limits where, the jerk-bounded comparison and the limit margins."""
    opt, robot = run.optimal, run.scenario.robot
    lines = [
        f"mobman retime: {run.scenario.source} (robot {robot.name}), grid {len(opt.s)} points, "
        f"margin {run.margin:g} on every URDF effort and velocity limit",
        f"path: the scenario's motion, s = its time; original duration {opt.path_duration:.4f} s",
        f"time-optimal, rest to rest: {opt.duration:.4f} s ({opt.duration / opt.path_duration:.3f} of the original)",
        "which limit governs the time law (switch: one interval between accelerating and braking):",
        f"  {'t [s]':>17}  {'s [s]':>17}  limit",
    ]
    for g in opt.segments:
        what = "switch" if g.kind == "switch" else f"{g.name} {g.kind}"
        lines.append(f"  {g.t_start:8.4f}-{g.t_end:<8.4f}  {g.s_start:8.4f}-{g.s_end:<8.4f}  {what}")
    sc, same = run.scaling, run.optimal_same_ends
    if sc is not None and same is not None:
        dt = float(run.scenario.t[1] - run.scenario.t[0])
        jerk_o, rate_o = smoothness(same.result)
        jerk_s, rate_s = smoothness(sc.result)
        lines += [
            f"jerk-bounded (q(k t), the soft-motion shape kept): k = {sc.k:.9g}, {sc.duration:.4f} s; first at its "
            f"limit: {sc.limiting} {sc.kind} at s={sc.at_s:.4f} s (t={sc.at_t:.4f} s)",
            f"time-optimal with the same boundary speeds (s' = k): {same.duration:.4f} s; the jerk-bounded motion "
            f"takes {100 * (sc.duration / same.duration - 1):.2f} % longer",
            f"smoothness (finite differences at dt = {dt:g} s; the time-optimal law's accelerations jump, so its",
            "values grow as 1/dt):",
            f"  {'':<14} {'peak |jerk| [rad/s^3]':>22} {'peak |d tau/dt| [N m/s]':>24}",
            f"  {'time-optimal':<14} {jerk_o:>22.4g} {rate_o:>24.4g}",
            f"  {'jerk-bounded':<14} {jerk_s:>22.4g} {rate_s:>24.4g}",
            f"  the jerk-bounded motion is {jerk_o / max(jerk_s, 1e-300):.3g} x smoother in jerk and "
            f"{rate_o / max(rate_s, 1e-300):.3g} x in torque rate; exact peak arm jerk "
            f"{np.max(np.abs(sc.motion.joint_jerk), initial=0.0):.4g}",
            "written: the jerk-bounded motion",
        ]
    else:
        lines.append("written: the time-optimal motion")
    residual, at = run.written.max_residual
    lines.append(f"largest no-slip residual of the written motion: {residual:.3g} m/s at t={at:.4f} s")
    lines.append(f"peaks of the written motion against the URDF limits (the retiming kept {run.margin:g} x these):")
    lines.append(limits_table(check_limits(robot, run.written)))
    return "\n".join(lines) + "\n"


def phase_plane_figure(run: RetimeRun) -> Figure:
    """s' against s: the limit curves, the controllable set's upper bound and the chosen law(s)."""
    opt = run.optimal
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    law = np.sqrt(opt.s_dot_squared)
    top = 1.6 * max(float(np.max(law)), run.scaling.k if run.scaling else 0.0)
    mid = 0.5 * (opt.s[:-1] + opt.s[1:])
    ax.plot(
        mid, np.sqrt(np.minimum(opt.max_velocity, top**2)), color="tab:red", label="limit curve (efforts and speeds)"
    )
    ax.plot(opt.s, np.sqrt(np.minimum(opt.speed_limit, top**2)), color="tab:orange", ls=":", label="speed limits alone")
    ax.plot(opt.s, np.sqrt(np.minimum(opt.controllable[:, 1], top**2)), color="tab:gray", ls="--",
            label="controllable set (upper bound)")  # fmt: skip
    ax.plot(opt.s, law, color="tab:blue", lw=2, label=f"time-optimal law ({opt.duration:.3f} s)")
    if run.scaling is not None and run.optimal_same_ends is not None:
        ax.axhline(run.scaling.k, color="tab:green", lw=2, label=f"jerk-bounded, s' = k ({run.scaling.duration:.3f} s)")
        same = run.optimal_same_ends
        ax.plot(same.s, np.sqrt(same.s_dot_squared), color="tab:purple", lw=1,
                label=f"time-optimal, s' = k at the ends ({same.duration:.3f} s)")  # fmt: skip
    ax.set_ylim(0, top)
    ax.set_xlabel("s: time of the original motion [s]")
    ax.set_ylabel("s' = ds/dt")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title("Phase plane of the time law")
    return fig


def torque_limits_figure(run: RetimeRun) -> Figure:
    """Every actuator's effort in the written motion against its limit (x margin), one panel each."""
    res, limits = run.written, run.optimal.limits
    m = len(limits.names)
    cols = 2 if m <= 4 else 3
    rows = -(-m // cols)
    fig = Figure(figsize=(4 * cols, 2.4 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, sharex=True, squeeze=False)).ravel()
    t = res.motion.t
    for k, ax in enumerate(axes):
        if k >= m:
            ax.set_visible(False)
            continue
        ax.plot(t, res.tau[:, k], lw=1.2)
        if np.isfinite(limits.effort[k]):
            for sign in (1, -1):
                ax.axhline(sign * limits.effort[k], color="tab:red", ls="--", lw=0.8)
        ax.set_title(limits.names[k], fontsize="small")
        ax.grid(True, alpha=0.3)
    for ax in axes[-cols:]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"Efforts of the retimed motion [N m or N]; dashed: the limits x {run.margin:g}")
    return fig


def retime_files(run: RetimeRun) -> dict[str, str | bytes]:
    """result.csv, summary.txt, figures (PNG, SVG) and animation.html of a run."""
    import dataclasses

    from mobman.report.summary import motion_summary

    sc = run.scenario
    verdicts = motion_summary(sc.robot, run.written, sc.slip_tolerance, sc.warnings, "the retimed motion:", sc.mu)
    summary = dataclasses.replace(verdicts, text=summary_text(run) + "\n" + verdicts.text)
    extra = {"phase_plane": phase_plane_figure(run), "torque_limits": torque_limits_figure(run)} if sc.figures else {}
    return scenario_files(sc, run.written, summary, extra)
