"""What ``mobman torques`` (and ``retime``) leave in their output directory, built in memory.

:func:`scenario_files` returns {file name: content} from a :class:`mobman.report.summary.Summary` (the
verdict on a motion, whose result carries its robot, and its text); the caller writes them all at once
(whole or not at all). ``index.html`` gathers the verdicts, the limits table, the figures and the
animation; every name and value in it is HTML-escaped. The paper's pages (:mod:`mobman.paper.pages`)
use the result files and the animation of this module.
"""

from __future__ import annotations

import contextlib
import html
from typing import TYPE_CHECKING, Any

import numpy as np

from mobman.analysis.contact import ContactResult, contact_columns, contact_summary
from mobman.analysis.verdicts import Verdict
from mobman.dynamics.inverse import TorqueResult
from mobman.errors import BudgetError
from mobman.files.results import file_checks, layout, result_columns, result_files
from mobman.files.scenario import Outputs
from mobman.report.drawing import Drawing, drawing, formats
from mobman.report.summary import Summary, is_skid_steer, slip_verdict

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from mobman.report.animation import Overlay

# mobman.report.figures (matplotlib) and mobman.report.animation (meshcat) are imported where a figure or an
# animation is made, so that `mobman view` and a scenario without figures or animation do not load them.

PAGE_STYLE = """body { font-family: sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.95em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; text-align: right; }
th { background: #eee; }
.warning { background: #fff3cd; border: 1px solid #e0b000; padding: 0.6em; }
iframe { width: 100%; height: 560px; border: 1px solid #bbb; }
figure { margin: 1.5em 0; } img { max-width: 100%; }"""
"""The style both pages share (index.html of mobman paper and of mobman torques)."""


ALL_OUTPUTS = Outputs()
"""Figures and animation, as a scenario has them unless its ``[outputs]`` says otherwise."""
MAX_FRAMES = 20_000
"""An animation longer than this many frames (11 minutes at 30 frames/s) is refused before it is recorded."""


def check_frames(span: float, max_frames: int | None = None) -> None:
    """A :class:`BudgetError` when an animation of ``span`` seconds needs more than ``max_frames`` frames."""
    from mobman.report.animation import FRAME_RATE

    limit = MAX_FRAMES if max_frames is None else max_frames
    if span * FRAME_RATE > limit:
        raise BudgetError(f"animation frames ({FRAME_RATE} per second over {span:g} s)", span * FRAME_RATE, limit,
                          "--max-samples, or [outputs] animation = false")  # fmt: skip


def contact_overlays(contact: ContactResult | None) -> list[Overlay]:
    """The zero-moment point (a moving red sphere) and the support polygon (a moving green outline)."""
    from mobman.report.animation import Overlay

    if contact is None:
        return []
    z = contact.geometry.ground_z + 0.005
    zmp = np.concatenate([contact.zmp, np.full((len(contact.zmp), 1), z)], axis=1)[:, None, :]
    poly = contact.polygon_world()
    poly = np.concatenate([poly, np.full((*poly.shape[:2], 1), z)], axis=2)
    return [Overlay("zmp", (0.85, 0.1, 0.1), zmp), Overlay("support_polygon", (0.1, 0.6, 0.2), poly)]


def result_animation(result: TorqueResult, max_frames: int | None = None, contact: ContactResult | None = None) -> str:
    """animation.html of a torque result (with the ZMP and support polygon of ``contact`` when given)."""
    from mobman.report.animation import animation_html

    robot, m = result.robot, result.motion
    check_frames(float(m.t[-1] - m.t[0]), max_frames)
    q, _, _ = robot.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
    return animation_html(robot, m.t, q, overlays=contact_overlays(contact))


def result_file_set(stem: str, verdict: Verdict) -> dict[str, str]:
    """``{stem}.csv`` and its sidecar: the result's columns, then the contact analysis's when there is one."""
    result, contact = verdict.result, verdict.contact
    robot = result.robot
    columns, units = result_columns(result, layout(robot)), dict[str, str]()
    if contact is not None:
        more, units = contact_columns(contact)
        columns.update(more)
    return result_files(stem, robot, columns, units, file_checks(verdict.slip_tolerance))


FIGURES_MODULE = "mobman.report.figures"


def scenario_recipes(summary: Summary) -> list[tuple[str, str, tuple[Any, ...]]]:
    """The figures of ``mobman torques`` as recipes (name, ``"module:function"``, arguments), from the verdict
    on the motion (whose result carries the robot)."""
    result = summary.verdict.result
    robot, f = result.robot, FIGURES_MODULE
    cols = layout(robot)
    steering = robot.base.steering_joints if robot.base is not None else ()
    kinds = (*("revolute" if m in steering else "wheel" for m in robot.base_actuators), *cols.kinds)
    checks = summary.checks
    recipes: list[tuple[str, str, tuple[Any, ...]]] = []
    if cols.joints:  # a platform without an arm has no joint motion to draw
        recipes.append(("joint_motion", f"{f}:joint_trajectory_figure",
                        (result, f"{robot.name}: joint motion", cols.joints, cols.kinds)))  # fmt: skip
    recipes += [
        ("torques", f"{f}:actuator_torques_figure",
         (result, robot.actuators, kinds, f"{robot.name}: actuator efforts")),
        ("utilisation", f"{f}:utilisation_figure", (result, robot.actuators, [c.effort_limit for c in checks],
         [c.velocity_limit for c in checks], f"{robot.name}: effort and speed against the {limits_phrase(summary)}")),
        ("platform_path", f"{f}:platform_path_figure", ({"scenario": result}, robot.reference_offset)),
        ("constraint_residual", f"{f}:residual_figure", ({"scenario": result},)),
    ]  # fmt: skip
    if summary.contact is not None:
        recipes.append(("ground_contact", "mobman.report.contact_figures:contact_figure",
                        (summary.contact, f"{robot.name}: ground contact")))  # fmt: skip
    return recipes


DRAWN_FIRST = ("joint_motion", "ground_contact")
"""The figures that take longest to draw (about twice the others: benchmarks/end_to_end.py), handed to the
workers first."""


SCENARIO_FIGURES = (
    ("joint_motion", "Joint motion: position, velocity, acceleration and jerk of every arm joint"),
    ("torques", "Actuator efforts: wheel torques, joint torques [N m] and forces [N]"),
    ("utilisation", "Each actuator's |effort| and |speed| as a percentage of its URDF limit"),
    ("platform_path", "Paths of F, G and the end effector"),
    ("constraint_residual", "No-slip residual A(q) q_dot of Eq. (11)"),
    ("ground_contact", "Ground contact: ZMP inside the support polygon, tip-over margin, friction usage, loads"),
    ("measured_effort", "Recorded efforts (JointState.effort) against the model's (mobman torques --bag)"),
)


def scenario_files(
    summary: Summary,
    source: str,
    outputs: Outputs = ALL_OUTPUTS,
    extra_figures: dict[str, Figure] | None = None,
    max_frames: int | None = None,
    figures: Drawing | None = None,
) -> dict[str, str | bytes]:
    """What ``mobman torques`` writes: result.csv + .json, summary.txt, figures, animation.html, index.html.

    ``summary``: the verdict on the motion (whose result carries the robot) and its text; ``source``: the
    scenario it came from (for the page); ``outputs``: what to draw beside the files (the figures as SVG too
    with ``outputs.svg``). ``extra_figures``:
    more figures by name (drawn and written like the others when figures are on). ``max_frames``: the
    animation's frame budget (default :data:`MAX_FRAMES`; ``--max-samples``). ``figures``: workers started
    earlier (:func:`mobman.report.drawing.drawing`) to draw the figures; by default they are started here.
    """
    result = summary.verdict.result
    files: dict[str, str | bytes] = {**result_file_set("result", summary.verdict)}
    files["summary.txt"] = summary.text
    kinds = formats(outputs.svg)
    with contextlib.ExitStack() as stack:
        if outputs.figures:
            if figures is None:
                figures = stack.enter_context(drawing(kinds=kinds))
            for recipe in sorted(scenario_recipes(summary), key=lambda r: r[0] not in DRAWN_FIRST):
                figures.draw(*recipe, kinds=kinds)  # the longest first, so that the workers end together
        if outputs.animation:  # recorded while the figures are drawn
            files["animation.html"] = result_animation(result, max_frames, contact=summary.contact)
        if outputs.figures and figures is not None:  # figures is set above whenever they are on
            extra = {}
            if extra_figures:  # already built here: drawn here while the workers draw the others
                from mobman.report.figures import render_files

                extra = render_files(extra_figures, workers=1, kinds=kinds)
            files.update(figures.files())
            files.update(extra)
    files["index.html"] = scenario_index_html(summary, source, files)
    return files


def figure_html(name: str, caption: str, svg: bool) -> str:
    """A figure of a page: its PNG, its caption and a link to its SVG where one is written (escaped)."""
    e = html.escape
    link = f' (<a href="{e(name)}.svg">SVG</a>)' if svg else ""
    return f'<figure><img src="{e(name)}.png" alt="{e(caption)}"><figcaption>{e(caption)}{link}</figcaption></figure>'


def limits_phrase(summary: Summary) -> str:
    """ "URDF limits", or "limits (URDF and [limits])" where a scenario's ``[limits]`` gave some."""
    return "limits (URDF and [limits])" if any(c.given for c in summary.checks) else "URDF limits"


def scenario_index_html(summary: Summary, source: str, files: dict[str, str | bytes]) -> str:
    """The one page of ``mobman torques``: verdicts, warnings, limits, animation, figures (escaped)."""
    e = html.escape
    robot, t = summary.verdict.result.robot, summary.verdict.result.motion.t
    which = limits_phrase(summary)
    rows = []
    for c in summary.checks:
        pos_u, vel_u, eff_u = c.units
        flag = ' class="exceeds"' if c.exceeded else ""
        rows.append(
            f"<tr{flag}><td>{e(c.name)}</td><td>{e(c.kind)}</td><td>{c.peak_torque:.4g} {e(eff_u)}</td>"
            f"<td>{c.torque_time:.2f}</td><td>{c.effort_limit:.4g}</td><td>{c.torque_margin:.4g}</td>"
            f"<td>{c.peak_speed:.4g} {e(vel_u)}</td><td>{c.speed_time:.2f}</td><td>{c.velocity_limit:.4g}</td>"
            f"<td>{c.speed_margin:.4g}</td>"
            + (
                "<td>turns freely</td><td>-</td></tr>"
                if c.kind == "wheel"
                else f"<td>{c.position_min:.4g}..{c.position_max:.4g} {e(pos_u)}</td>"
                f"<td>{c.position_margin:.4g}</td></tr>"
            )
        )
    verdict = slip_verdict(summary.residual, summary.residual_time, summary.slip_tolerance,
                           is_skid_steer(summary.verdict))  # fmt: skip
    warning_items = "".join(f"<li>{e(w)}</li>" for w in summary.warnings)
    warnings = f'<div class="warning"><p>Warnings:</p><ul>{warning_items}</ul></div>' if summary.warnings else ""
    exceeded = [c.name for c in summary.checks if c.exceeded]
    limits_verdict = (
        f'<p class="warning">!! EXCEEDS: {e(", ".join(exceeded))} beyond their {e(which)}.</p>'
        if exceeded
        else "<p>Every actuator stays within its URDF effort, speed and position limits.</p>"
        if which == "URDF limits"
        else f"<p>Every actuator stays within its effort, speed and position {e(which)}.</p>"
    )
    figures = "\n".join(
        figure_html(name, caption, f"{name}.svg" in files)
        for name, caption in SCENARIO_FIGURES
        if f"{name}.png" in files
    )
    animation = (
        '<h2>Animation</h2>\n<iframe src="animation.html" title="animation of the robot"></iframe>'
        if "animation.html" in files
        else ""
    )
    slip_class = ' class="warning"' if summary.slips else ""
    contact = ""
    if summary.contact is not None:
        lines = contact_summary(summary.contact)
        flagged = summary.contact.tips or summary.contact.slides
        css = ' class="warning"' if flagged else ""
        contact = f"<p{css}>" + "<br>".join(e(x) for x in lines) + "</p>"
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>mobman torques: {e(robot.name)}, {e(source)}</title>
<style>
{PAGE_STYLE}
td:first-child, td:nth-child(2) {{ text-align: left; }}
tr.exceeds td {{ background: #fdd; }}
</style>
</head>
<body>
<h1>{e(robot.name)}: efforts along {e(source)}</h1>
<p>Robot from {e(robot.source)}; {len(t)} samples over {t[-1]:g} s.
Result: <a href="result.csv">result.csv</a> (units and joints in <a href="result.json">result.json</a>),
<a href="summary.txt">summary.txt</a>.</p>
<p{slip_class}>{e(verdict)}</p>
{contact}
{limits_verdict}
{warnings}
<h2>Actuators against their {e(which)}</h2>
<table>
<tr><th>actuator</th><th>type</th><th>peak |effort|</th><th>at t [s]</th><th>limit</th><th>margin</th>
<th>peak |speed|</th><th>at t [s]</th><th>limit</th><th>margin</th><th>position range</th><th>margin</th></tr>
{chr(10).join(rows)}
</table>
{animation}
<h2>Figures</h2>
{figures}
</body>
</html>
"""
