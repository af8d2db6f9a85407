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
from mobman.dynamics.inverse import TorqueResult, torques
from mobman.files.scenario import Scenario
from mobman.report.pages import scenario_files
from mobman.report.summary import motion_summary
from mobman.retime.between import DENSE
from mobman.retime.ground import FACETS, BaseGroundPath, GroundOptions
from mobman.retime.jerk import (
    CHECK,
    PER_SPAN,
    SPANS,
    JerkBounded,
    jerk_terms,
    refine_jerk_bounded,
    scenario_jerk_limits,
)
from mobman.retime.limits import unlimited_actuators
from mobman.retime.optimal import Retiming, retime
from mobman.retime.path import GeometricPath, refuse_skid_steer
from mobman.retime.reachability import RetimeError
from mobman.retime.scaling import UniformScaling, scale_uniformly
from mobman.robot.units import units_of


@dataclass(frozen=True)
class RetimeRun:
    """One ``mobman retime`` run.

    Attributes:
        scenario: the scenario whose motion is the path.
        optimal: the time-optimal law, rest to rest.
        scaling: the uniform scaling within the same limits and the jerk limits (None unless jerk-bounded).
        optimal_same_ends: the time-optimal law with the scaled motion's boundary speeds (s' = k), None
            unless ``scaling`` is given: the fair comparison.
        jerk: the jerk-bounded law beyond uniform scaling (None unless jerk-bounded): the one written then.
        grid: grid points; margin: factor on the actuator limits; ground: the ground conditions (None: off).
    """

    scenario: Scenario
    optimal: Retiming
    scaling: UniformScaling | None
    optimal_same_ends: Retiming | None
    grid: int
    margin: float
    ground: GroundOptions | None = None
    jerk: JerkBounded | None = None
    jerk_result: TorqueResult | None = None
    jerk_scale: float = 1.0

    @property
    def written(self) -> TorqueResult:
        """The motion written to result.csv: the jerk-bounded law with ``--jerk-bounded``, else the time-optimal."""
        return self.optimal.result if self.jerk_result is None else self.jerk_result

    @property
    def ground_applied(self) -> bool:
        return self.optimal.ground is not None


def run_retime(
    scenario: Scenario,
    *,
    grid: int = 1000,
    margin: float = 1.0,
    jerk_bounded: bool = False,
    max_samples: int | None = None,
    ground: bool = True,
    tip_margin: float = 0.0,
    friction_margin: float = 0.0,
    allow_unlimited: bool = False,
    jerk_scale: float = 1.0,
) -> RetimeRun:
    """Retime a scenario's motion (jerk-bounded with ``jerk_bounded``), sampled at its own step.

    ``ground``: keep the ZMP ``tip_margin`` [m] inside the support polygon, the drive wheels' friction usage
    below 1 - ``friction_margin`` with the scenario's mu, and their loads >= 0 (when the robot has a support
    polygon). ``jerk_scale``: the jerk-bounded law's jerk limits are this times each actuator's peak jerk in
    the scenario's motion (1: the scenario's own). ``max_samples``: the most samples of a retimed motion
    (default :data:`mobman.motion.MAX_SAMPLES`).
    """
    refuse_skid_steer(scenario.robot)
    if jerk_bounded and not scenario.robot.is_differential:
        raise RetimeError(
            f"retime --jerk-bounded supports the differential drive only (its wheels' jerks along the path); this is "
            f"a {scenario.robot.base_kind} base: retime it without --jerk-bounded"
        )
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    dt = float(scenario.t[1] - scenario.t[0])
    options = GroundOptions(scenario.mu, tip_margin, friction_margin) if ground else None
    common = {"grid": grid, "margin": margin, "dt": dt, "max_samples": max_samples, "ground": options,
              "allow_unlimited": allow_unlimited}  # fmt: skip
    optimal = retime(robot, path, **common)  # type: ignore[arg-type]
    if not jerk_bounded:
        return RetimeRun(scenario, optimal, None, None, grid, margin, options)
    s = np.linspace(0.0, path.length, SPANS * PER_SPAN * CHECK + 1)
    if not (np.isfinite(jerk_scale) and jerk_scale > 0):
        raise RetimeError(f"the jerk scale must be positive and finite (--jerk-scale), got {jerk_scale!r}")
    limits = jerk_scale * scenario_jerk_limits(jerk_terms(robot, path, s))
    scaling = scale_uniformly(robot, path, jerk_limits=limits, **common)  # type: ignore[arg-type]
    # The scaled motion starts and ends at s' = k, which may put a limit at its bound there; the grid's
    # checks between points can make that speed just infeasible for the time-optimal law. The comparison
    # then starts the least below k that is feasible (at most 1 % below), or is left out.
    same = None
    for below in BOUNDARY_MARGINS:
        ends = scaling.k * (1.0 - below)
        try:
            same = retime(robot, path, start_speed=ends, end_speed=ends, **common)  # type: ignore[arg-type]
            break
        except RetimeError:
            continue
    jerk = refine_jerk_bounded(robot, path, scaling.limits, scaling.k * (1 - JERK_START), ground=options,
                               jerk_limits=limits, dt=dt, max_samples=max_samples)  # fmt: skip
    return RetimeRun(scenario, optimal, scaling, same, grid, margin, options, jerk, torques(robot, jerk.motion),
                     jerk_scale)  # fmt: skip


BOUNDARY_MARGINS = (0.0, 1e-6, 1e-4, 1e-3, 1e-2)
"""How far below k the jerk-bounded comparison's boundary speeds may be, tried in turn."""
JERK_START = 1e-6
"""The jerk-bounded refinement starts this fraction below the uniform scaling's k (its limits are kept to
rounding, not beyond)."""
VERDICT_RTOL = 1e-6
"""Relative excess over a limit in the written motion's samples that makes the run an error."""


def _percent(a: float, b: float) -> str:
    """Duration a against b in words: "12.34 % shorter than", "0.56 % longer than" or "as long (within 0.005 %) as"."""
    change = 100.0 * (a / b - 1.0)
    if abs(change) < 5e-3:
        return "as long (within 0.005 %) as"
    return f"{abs(change):.2f} % {'longer' if change > 0 else 'shorter'} than"


def violations(run: RetimeRun, contact: object | None = None) -> list[str]:
    """What the written motion breaks: its law's dense checks, its samples' efforts and speeds, and the ground.

    ``contact``: the written motion's :class:`mobman.contact.ContactResult` (None: not analysed). The ground
    conditions count only when they were applied (not with ``--no-ground``).
    """
    out = list(run.optimal.violations if run.jerk is None else run.jerk.violations)
    res, limits = run.written, run.optimal.limits
    _, speeds = res.actuator_states()
    for k, name in enumerate(limits.names):
        for what, values, bound in (("effort", res.tau[:, k], limits.effort[k]),
                                    ("speed", speeds[:, k], limits.velocity[k])):  # fmt: skip
            i = int(np.argmax(np.abs(values)))
            if np.isfinite(bound) and abs(values[i]) > bound * (1 + VERDICT_RTOL):
                out.append(f"{name} {what} {abs(values[i]):.4g} exceeds its limit {bound:.4g} (x margin "
                           f"{run.margin:g}) at t={res.motion.t[i]:.3f} s")  # fmt: skip
    if run.ground is not None and run.ground_applied:
        if contact is None:
            out.append("the ground contact of the written motion could not be analysed")
        else:
            margin, at = contact.min_tip_margin  # type: ignore[attr-defined]
            if margin < run.ground.tip_margin - VERDICT_RTOL:
                out.append(f"the tip-over margin falls to {margin:.4g} m at t={at:.3f} s, below "
                           f"{run.ground.tip_margin:g} m")  # fmt: skip
            usage, at, wheel = contact.max_friction_usage  # type: ignore[attr-defined]
            if usage > 1 - run.ground.friction_margin + VERDICT_RTOL:
                name = contact.wheel_name(wheel)  # type: ignore[attr-defined]
                out.append(f"the {name}'s friction usage reaches {usage:.4g} at "
                           f"t={at:.3f} s, above 1 - {run.ground.friction_margin:g}")  # fmt: skip
    return out


def _ground_lines(run: RetimeRun) -> list[str]:
    opt = run.optimal
    if opt.ground is None:
        return [f"ground conditions {opt.ground_note}"]
    g = opt.ground.options
    if isinstance(opt.ground, BaseGroundPath):
        return [
            f"ground conditions kept: ZMP at least {g.tip_margin:g} m inside each point's support polygon (the "
            f"contacts where the steering puts them), every wheel's friction usage <= {1 - g.friction_margin:g} "
            f"(mu={g.mu:g}, a {FACETS}-facet pyramid inside the cone, the force from that wheel's multipliers), "
            "every wheel's load >= 0",
            f"  (exact linear rows of every stage, checked on {DENSE} samples per interval and tightened until they "
            "hold)",
        ]
    return [
        f"ground conditions kept: ZMP at least {g.tip_margin:g} m inside the support polygon, drive-wheel friction "
        f"usage <= {1 - g.friction_margin:g} (mu={g.mu:g}, a {FACETS}-facet pyramid inside the cone), drive-wheel "
        "loads >= 0",
        "  (linear rows of every stage; the lateral share of the friction rows linearised at each grid point,",
        f"  the rows checked with the exact share on {DENSE} samples per interval and tightened until they hold)",
    ]


MOVING_END = 1e-9
"""A path whose rate at an end exceeds this [m/s, rad/s] moves there (a profile's final state rounds to rest)."""


def moving_ends(scenario: Scenario) -> list[str]:
    """Where the scenario's own motion moves at its start or end, how: F's speed, the turn rate and the fastest
    joint's rate; the time-optimal law goes rest to rest, so its motion starts (ends) at rest where the
    scenario's moves. [] when the path is at rest at both ends."""
    path = GeometricPath.of_scenario(scenario)
    ends = path.sample(np.array([0.0, path.length]))
    robot = scenario.robot
    out = []
    for end, rates in zip(("start", "end"), ends.q_dot):
        parts = []
        if (speed := float(np.hypot(rates[0], rates[1]))) > MOVING_END:
            parts.append(f"F at {speed:.4g} m/s")
        if abs(rates[2]) > MOVING_END:
            parts.append(f"phi at {rates[2]:.4g} rad/s")
        if robot.arm_joints and abs(rates[3 + (k := int(np.argmax(np.abs(rates[3:]))))]) > MOVING_END:
            name = robot.arm_joints[k]
            parts.append(f"{name} at {rates[3 + k]:.4g} {units_of(robot.axis_kind(name)).velocity}")
        if parts:
            out.append(f"at its {end} {', '.join(parts)}")
    return out


def summary_text(run: RetimeRun) -> str:
    """Durations, which limit governs where, the jerk-bounded comparison and the limit margins."""
    opt, robot = run.optimal, run.scenario.robot
    lines = [
        f"mobman retime: {run.scenario.source} (robot {robot.name}), grid {len(opt.s)} points, "
        f"margin {run.margin:g} on every effort and velocity limit",
        f"path: the scenario's motion, s = its time; original duration {opt.path_duration:.4f} s",
        *_ground_lines(run),
        f"time-optimal, rest to rest: {opt.duration:.4f} s ({opt.duration / opt.path_duration:.3f} of the original; "
        f"{opt.rounds} solves)",
        *(
            [f"note: the scenario's motion is not at rest at its ends ({'; '.join(moving)}): the time-optimal law "
             "starts and ends at rest, so its motion leaves from (arrives at) another state than the scenario's"]
            if (moving := moving_ends(run.scenario)) else []
        ),  # fmt: skip
        "which limit governs the time law (switch: one interval between accelerating and braking):",
        f"  {'t [s]':>17}  {'s [s]':>17}  limit",
    ]
    for g in opt.segments:
        what = "switch" if g.kind == "switch" else f"{g.kind}: {g.name}"
        lines.append(f"  {g.t_start:8.4f}-{g.t_end:<8.4f}  {g.s_start:8.4f}-{g.s_end:<8.4f}  {what}")
    free = unlimited_actuators(opt.limits)
    if free:
        lines.append(f"!! no effort or velocity limit (--allow-unlimited): {', '.join(free)}")
    sc, same, jb = run.scaling, run.optimal_same_ends, run.jerk
    if sc is not None and jb is not None:
        finite = np.isfinite(jb.jerk_limits)
        lines += [
            f"jerk-bounded: every actuator's jerk within {run.jerk_scale:g} x its peak in the scenario's motion (a "
            "soft-motion joint's jmax)",
            f"  uniform scaling q(k t): k = {sc.k:.6g}, {sc.duration:.4f} s; first at its limit: {sc.kind} of "
            f"{sc.limiting} at s={sc.at_s:.4f} s",
            f"  refined law (sequential linear programming from the uniform scaling, {jb.iterations} programmes, "
            f"{jb.accepted} steps taken): {jb.duration:.4f} s, {_percent(jb.duration, sc.duration)} the uniform "
            "scaling",
        ]
        if same is not None:
            lines.append(f"  jerk-free optimum with the same boundary speeds (s' = k): {same.duration:.4f} s; the "
                         f"refined law is {_percent(jb.duration, same.duration)} it")  # fmt: skip
        ratio = jb.peak_jerk[finite] / jb.jerk_limits[finite]
        lines.append(
            f"  peak jerk / limit of the refined law: largest {float(np.max(ratio, initial=0.0)):.4f} "
            f"({', '.join(f'{n} {r:.3f}' for n, r in zip(np.array(opt.limits.names)[finite], ratio))})"
        )
        lines.append("written: the jerk-bounded refined law")
    else:
        lines.append("written: the time-optimal motion")
    damping, friction = robot.dissipation()
    if np.any(damping) or np.any(friction):
        lines.append("the time law leaves out the joints' URDF damping and friction (d v + f tanh(v / v_eps) is "
                     "not of the form a s'' + b s'^2 + c); the written efforts and the table below include them")
    residual, at = run.written.max_residual
    lines.append(f"largest no-slip residual of the written motion: {residual:.3g} m/s at t={at:.4f} s")
    which = "URDF limits" if not robot.given_limits else "limits (URDF and [limits])"
    lines.append(f"peaks of the written motion against the {which} (the retiming kept {run.margin:g} x these):")
    lines.append(limits_table(check_limits(run.written)))
    return "\n".join(lines) + "\n"


COLOURS = {"effort": "tab:red", "lateral force": "tab:pink", "speed": "tab:orange", "tip-over": "tab:brown",
           "normal load": "tab:olive", "friction": "tab:purple", "switch": "tab:blue"}  # fmt: skip


def phase_plane_figure(run: RetimeRun) -> Figure:
    """s' against s: each kind of limit's curve, the controllable set and the law, coloured by what binds."""
    opt = run.optimal
    fig = Figure(figsize=(9, 5.5), layout="constrained")
    ax = fig.subplots()
    law = np.sqrt(opt.s_dot_squared)
    top = 1.6 * max(float(np.max(law)), run.scaling.k if run.scaling else 0.0)
    mid = 0.5 * (opt.s[:-1] + opt.s[1:])
    for kind, curve in opt.curves.items():
        if np.isfinite(curve).any():
            ax.plot(mid, np.sqrt(np.clip(curve, 0.0, top**2)), color=COLOURS.get(kind, "black"), lw=1, ls=":",
                    label=f"{kind} limits alone")  # fmt: skip
    ax.plot(opt.s, np.sqrt(np.minimum(opt.controllable[:, 1], top**2)), color="tab:gray", ls="--",
            label="controllable set (upper bound)")  # fmt: skip
    shown: set[str] = set()
    for g in opt.segments:  # the law, each stretch in the colour of the limit that binds there
        part = (opt.s >= g.s_start) & (opt.s <= g.s_end)
        label = None if g.kind in shown else f"law where {g.kind} binds" if g.kind != "switch" else "law: switch"
        shown.add(g.kind)
        ax.plot(opt.s[part], law[part], color=COLOURS.get(g.kind, "black"), lw=2.5, label=label)
    if run.scaling is not None and run.jerk is not None:
        ax.axhline(run.scaling.k, color="tab:green", lw=1.5,
                   label=f"uniform scaling, s' = k ({run.scaling.duration:.3f} s)")  # fmt: skip
        ax.plot(run.jerk.s, np.sqrt(run.jerk.x), color="tab:cyan", lw=2,
                label=f"jerk-bounded law ({run.jerk.duration:.3f} s)")  # fmt: skip
    ax.set_ylim(0, top)
    ax.set_xlabel("s: time of the original motion [s]")
    ax.set_ylabel("s' = ds/dt")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="x-small")
    ax.set_title(f"Phase plane: time-optimal law ({opt.duration:.3f} s) and what limits it")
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
    """result.csv, summary.txt, figures (PNG; SVG too with the scenario's ``svg``) and animation.html of a run."""
    return retime_outputs(run)[0]


def retime_outputs(run: RetimeRun) -> tuple[dict[str, str | bytes], list[str]]:
    """The files of a run and what its written motion breaks (:func:`violations`; empty: nothing)."""
    import dataclasses

    sc = run.scenario
    verdicts = motion_summary(sc.verdict(run.written), "the retimed motion:")
    broken = violations(run, verdicts.contact)
    text = summary_text(run) + "".join(f"!! BREAKS: {v}\n" for v in broken) + "\n" + verdicts.text
    summary = dataclasses.replace(verdicts, text=text)
    outputs = sc.outputs
    extra = {}
    if outputs.figures:
        extra = {"phase_plane": phase_plane_figure(run), "torque_limits": torque_limits_figure(run)}
    return scenario_files(summary, sc.source, outputs, extra), broken
