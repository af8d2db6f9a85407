"""Everything ``mobman paper`` leaves in its output directory, built in memory.

:func:`paper_files` returns {file name: content}; the caller writes them
all at once (whole or not at all). ``index.html`` gathers the summary
table, the residuals, the figures and the animation; every name and value
in it is HTML-escaped.
"""

from __future__ import annotations

import contextlib
import html
from typing import TYPE_CHECKING, Any

from mobman.analysis.contact import contact_summary
from mobman.analysis.verdicts import analyse
from mobman.paper.study import SLIP_TOLERANCE, PaperStudy, summary_rows, summary_table
from mobman.report.drawing import Drawing, drawing, formats
from mobman.report.pages import FIGURES_MODULE, PAGE_STYLE, figure_html, result_animation, result_file_set
from mobman.report.summary import slip_verdict

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FIGURES = (
    ("fig2_soft_motion", "Figure 2: soft-motion trajectory of both joints"),
    ("fig3_poly7", "Figure 3: seventh-order polynomial trajectory of both joints"),
    ("fig4_joint1_torque", "Figure 4: torque of joint 1"),
    ("fig5_joint2_torque", "Figure 5: torque of joint 2"),
    ("fig6_right_wheel_torque", "Figure 6: right wheel torque"),
    ("fig7_left_wheel_torque", "Figure 7: left wheel torque"),
    ("platform_path", "Paths of F, G and the end effector, published and feasible platform motion"),
    ("constraint_residual", "No-slip residual A(q) q_dot of Eq. (11), published and feasible platform motion"),
)
ANIMATED = "soft_motion"  # the trajectory shown in animation.html


def study_recipes(study: PaperStudy) -> list[tuple[str, str, tuple[Any, ...]]]:
    """The paper's Figures 2-7 of one study as recipes (name, ``"module:function"``, arguments)."""
    res, f = study.results, FIGURES_MODULE
    return [
        ("fig2_soft_motion", f"{f}:joint_trajectory_figure",
         (res["soft_motion"], "Soft motion trajectory for both joints")),
        ("fig3_poly7", f"{f}:joint_trajectory_figure",
         (res["poly7"], "Seventh order polynomial trajectory for both joints")),
        ("fig4_joint1_torque", f"{f}:torque_comparison_figure", (res, 2, "Torque for joint 1")),
        ("fig5_joint2_torque", f"{f}:torque_comparison_figure", (res, 3, "Torque for joint 2")),
        ("fig6_right_wheel_torque", f"{f}:torque_comparison_figure", (res, 1, "Right wheel torque")),
        ("fig7_left_wheel_torque", f"{f}:torque_comparison_figure", (res, 0, "Left wheel torque")),
    ]  # fmt: skip


def platform_recipes(by_platform: dict[str, PaperStudy]) -> list[tuple[str, str, tuple[Any, ...]]]:
    """The figures setting the platform motions side by side, as recipes (the robot is the results')."""
    animated = {name: s.results[ANIMATED] for name, s in by_platform.items()}
    robot = next(iter(animated.values())).robot
    return [
        ("platform_path", f"{FIGURES_MODULE}:platform_path_figure", (animated, robot.reference_offset)),
        ("constraint_residual", f"{FIGURES_MODULE}:residual_figure", (animated,)),
    ]


def _figures(study: PaperStudy, by_platform: dict[str, PaperStudy]) -> dict[str, Figure]:
    from mobman.report.drawing import _figure

    recipes = study_recipes(study) + platform_recipes(by_platform)
    return {name: _figure(builder, args) for name, builder, args in recipes}


def index_html(study: PaperStudy, by_platform: dict[str, PaperStudy], svg: bool = False) -> str:
    """The one page: summary, residuals, animation and figures (all files relative to it; ``svg``: each figure
    links its SVG)."""
    e = html.escape
    rows = []
    for row in summary_rows(study):
        rows.append(
            f"<tr><td>{e(row.trajectory)}</td><td>{row.duration:.4f}</td><td>{e(row.actuator)}</td>"
            f"<td>{row.peak:.4f}</td><td>{row.peak_time:.2f}</td><td>{row.rms:.4f}</td></tr>"
        )
    residuals = []
    for name, s in by_platform.items():
        peak, at = s.results[ANIMATED].max_residual
        verdict = "the wheels would slip" if peak > SLIP_TOLERANCE else "no slip"
        residuals.append(f"<tr><td>{e(name)}</td><td>{peak:.4g}</td><td>{at:.2f}</td><td>{e(verdict)}</td></tr>")
    peak, at = study.results[ANIMATED].max_residual
    warning = ""
    if peak > SLIP_TOLERANCE:
        warning = (
            f'<p class="warning">Warning: the {e(study.platform)} platform motion violates the no-slip '
            f"constraint (Eq. (1)): largest residual {peak:.4g} m/s at t={at:.2f} s.</p>"
        )
    figures = "\n".join(figure_html(name, caption, svg) for name, caption in FIGURES)
    n = len(study.results[ANIMATED].motion.t)
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>mobman: the paper's study ({e(study.platform)} platform motion)</title>
<style>
{PAGE_STYLE}
td:first-child, td:nth-child(3) {{ text-align: left; }}
</style>
</head>
<body>
<h1>Jerk-bounded trajectories of a non-holonomic mobile manipulator</h1>
<p>{e(study.platform)} platform motion, time step {study.dt:g} s, {n} samples over 3.5 s.
Result files: <a href="soft_motion.csv">soft_motion.csv</a>, <a href="poly7.csv">poly7.csv</a>.</p>
{warning}
<h2>Torques</h2>
<table>
<tr><th>trajectory</th><th>duration [s]</th><th>actuator</th><th>peak |tau| [N m]</th><th>at t [s]</th>
<th>RMS [N m]</th></tr>
{chr(10).join(rows)}
</table>
<h2>No-slip constraint</h2>
<table>
<tr><th>platform motion</th><th>max |A(q) q_dot| [m/s]</th><th>at t [s]</th><th>verdict</th></tr>
{chr(10).join(residuals)}
</table>
<h2>Animation ({e(ANIMATED)} trajectory)</h2>
<iframe src="animation.html" title="animation of the robot"></iframe>
<h2>Figures</h2>
{figures}
</body>
</html>
"""


def paper_files(
    study: PaperStudy, by_platform: dict[str, PaperStudy], figures: Drawing | None = None, svg: bool = False
) -> dict[str, str | bytes]:
    """All output files of ``mobman paper``, by name (the robot is the one its results carry).

    Args:
        study: the study on the chosen platform motion.
        by_platform: the study on each platform motion (for the side-by-side figures).
        figures: workers already drawing :func:`study_recipes` and :func:`platform_recipes` (the CLI
            hands them over as each study is done, in its formats); by default they are drawn from here.
        svg: the figures drawn from here are written as SVG too.
    """
    from mobman.analysis.contact.analysis import DEFAULT_MU

    files: dict[str, str | bytes] = {}
    peak, at = study.results[ANIMATED].max_residual
    lines = [
        summary_table(study),
        "",
        f"{study.platform} platform motion: {slip_verdict(peak, at, SLIP_TOLERANCE)}",
        "",
        f"ground contact (mu={DEFAULT_MU:g}, the paper's robot on its ball casters):",
    ]
    contacts = {}
    for name, res in study.results.items():
        verdict = analyse(res, slip_tolerance=SLIP_TOLERANCE, mu=DEFAULT_MU)
        contact = verdict.contact
        if contact is not None:
            contacts[name] = contact
            lines += [f"  {name}: {line}" for line in contact_summary(contact)]
        lines += [f"  {name}: warning: {note}" for note in verdict.warnings]
        files.update(result_file_set(name, verdict))
    files["summary.txt"] = "\n".join(lines) + "\n"
    with contextlib.ExitStack() as stack:
        if figures is None:  # none handed over yet: all drawn now, beside the animation
            figures = stack.enter_context(drawing(kinds=formats(svg)))
            for recipe in study_recipes(study) + platform_recipes(by_platform):
                figures.draw(*recipe)
        files["animation.html"] = result_animation(study.results[ANIMATED], contact=contacts.get(ANIMATED))
        files.update(figures.files())
    files["index.html"] = index_html(study, by_platform, svg=f"{FIGURES[0][0]}.svg" in files)
    return files
