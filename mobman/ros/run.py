"""``mobman torques --bag``: a recorded run's verdicts, the same files as a scenario's, and the measured efforts.

The recording becomes a :class:`mobman.files.scenario.Scenario` (its platform and
joints the smoothed signals, its grid the recording's), so the efforts,
limits, slip, tip-over and friction are those of ``mobman torques SCENARIO``
(:func:`mobman.dynamics.inverse.torques`, :func:`mobman.report.summary.scenario_summary`,
:func:`mobman.report.pages.scenario_files`). Added: the recording's notes, the wheel
encoders against the odometry (the rim speed r (theta_dot_encoder -
theta_dot_odometry) of each wheel, with theta_dot_odometry from Eq. (2)), and
where efforts were recorded, each actuator's measured effort against the
model's (``effort_comparison.csv``, the ``measured_effort`` figure).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mobman.analysis.contact.analysis import DEFAULT_MU
from mobman.dynamics.inverse import TorqueResult, torques
from mobman.files.results import csv_text
from mobman.files.scenario import Scenario
from mobman.report.summary import Summary, scenario_summary
from mobman.ros.compare import EffortComparison, compare_efforts, comparison_figure, comparison_table
from mobman.ros.recording import Recording


def recording_scenario(recording: Recording, base: Scenario | None = None) -> Scenario:
    """The recording as a scenario (``base``: a scenario file's robot options, outputs, ground and payload)."""
    if base is not None:
        return dataclasses.replace(base, t=recording.t, platform=recording.platform, joints=recording.joints,
                                   warnings=(*base.warnings, *recording.warnings), sampled_check=False)  # fmt: skip
    return Scenario(recording.robot, recording.t, recording.platform, recording.joints, recording.slip_tolerance,
                    f"bag {recording.source}", warnings=recording.warnings, mu=DEFAULT_MU,
                    sampled_check=False)  # fmt: skip


@dataclass(frozen=True)
class EncoderCheck:
    """Wheel encoders against the odometry: largest rim-speed difference [m/s], its time [s] and wheel."""

    difference: float
    time: float
    wheel: str
    tolerance: float

    @property
    def slips(self) -> bool:
        return self.difference > self.tolerance

    def line(self) -> str:
        if self.slips:
            return (f"!! WHEELS SLIP: the {self.wheel} wheel's encoder and the odometry differ by "
                    f"{self.difference:.4g} m/s at the rim at t={self.time:.2f} s "
                    f"(tolerance {self.tolerance:g} m/s)")  # fmt: skip
        return (f"wheel encoders agree with the odometry: largest rim-speed difference {self.difference:.3g} m/s "
                f"({self.wheel}, t={self.time:.2f} s; tolerance {self.tolerance:g} m/s)")  # fmt: skip


def encoder_check(recording: Recording, result: TorqueResult) -> EncoderCheck | None:
    """r |theta_dot (encoders) - theta_dot (Eq. (2) of the odometry)| at its largest, or None without encoders."""
    if recording.encoder_rate is None:
        return None
    wheels = recording.robot.wheels
    radii = np.array([w.radius for w in wheels])
    k_wheels = recording.encoder_rate.shape[1]  # a base's wheel columns come first (robot.base_joints)
    diff = np.abs(recording.encoder_rate - result.wheel_rate[:, :k_wheels]) * radii[:k_wheels]
    i, k = np.unravel_index(int(np.argmax(diff)), diff.shape)
    names = ("left", "right") if recording.robot.is_differential else tuple(w.joint for w in wheels)
    return EncoderCheck(float(diff[i, k]), float(recording.t[i]), names[k], recording.slip_tolerance)


@dataclass(frozen=True)
class BagRun:
    """A recorded run's torques and verdicts."""

    recording: Recording
    scenario: Scenario
    result: TorqueResult
    summary: Summary
    encoders: EncoderCheck | None
    comparison: tuple[EffortComparison, ...]


def effort_units(result_robot) -> list[str]:  # type: ignore[no-untyped-def]
    return [result_robot.actuator_units(name).effort for name in result_robot.actuators]


def run_bag(recording: Recording, base: Scenario | None = None, warnings: Sequence[str] = ()) -> BagRun:
    """The torques of a recorded run and its summary (notes, encoders and the effort table first)."""
    from mobman.ros.recording import require_recordable

    scenario = recording_scenario(recording, base)
    require_recordable(scenario.robot)
    result = torques(scenario.robot, scenario.motion())
    encoders = encoder_check(recording, result)
    more = [encoders.line()] if encoders is not None and encoders.slips else []
    summary = scenario_summary(scenario, result, [*scenario.warnings, *more, *warnings])
    units = effort_units(scenario.robot)
    rows = compare_efforts(recording.t, recording.measured_effort, result.tau, scenario.robot.actuators, units)
    head = [*recording.notes, *([encoders.line()] if encoders is not None else []), comparison_table(rows), ""]
    summary = dataclasses.replace(summary, text="\n".join(head) + "\n" + summary.text)
    return BagRun(recording, scenario, result, summary, encoders, rows)


LIMITS_HEADING = "<h2>Actuators against their URDF limits</h2>"


def _with_recording(page: str, run: BagRun) -> str:
    """The scenario page with the recording's notes, the encoder check and the effort table before the limits."""
    import html

    e = html.escape
    lines = [*run.recording.notes, *([run.encoders.line()] if run.encoders is not None else [])]
    rows = "".join(
        f"<tr><td>{e(c.name)}</td><td>{c.rms:.4g}</td><td>{c.peak:.4g}</td><td>{c.peak_time:.2f}</td>"
        f"<td>{c.correlation:.4f}</td><td>{c.offset:.4g}</td><td>{e(c.unit)}</td></tr>"
        for c in run.comparison
    )
    table = (
        "<h2>Measured effort against the model's (measured - model)</h2>\n<table><tr><th>actuator</th><th>RMS</th>"
        "<th>peak</th><th>at t [s]</th><th>correlation</th><th>best offset [s]</th><th>unit</th></tr>"
        f"{rows}</table>\n"
        if run.comparison
        else "<p>No efforts recorded (JointState.effort is empty).</p>\n"
    )
    block = "<h2>Recorded run</h2>\n<p>" + "<br>".join(e(x) for x in lines) + "</p>\n" + table
    return page.replace(LIMITS_HEADING, block + LIMITS_HEADING, 1)


def bag_files(run: BagRun, max_frames: int | None = None) -> dict[str, str | bytes]:
    """``mobman torques``'s files for the run, plus effort_comparison.csv and the measured_effort figure."""
    from mobman.report.pages import scenario_files

    rec, sc, result = run.recording, run.scenario, run.result
    units = effort_units(sc.robot)
    extra = {}
    if sc.figures and rec.measured_effort:
        extra["measured_effort"] = comparison_figure(rec.t, rec.measured_effort, result.tau, sc.robot.actuators, units)
    files = scenario_files(run.summary, sc.source, sc.outputs, extra, max_frames=max_frames)
    files["index.html"] = _with_recording(str(files["index.html"]), run)
    if rec.measured_effort:
        columns = {"t": rec.t}
        for k, name in enumerate(sc.robot.actuators):
            if name in rec.measured_effort:
                columns[f"{name}_measured"] = rec.measured_effort[name]
                columns[f"{name}_model"] = result.tau[:, k]
        files["effort_comparison.csv"] = csv_text(columns)
    return files
