"""What ``mobman torques`` tells: a :class:`mobman.analysis.verdicts.Verdict` as text.

The same :class:`Summary` feeds stdout, ``summary.txt``, ``index.html`` and
``--strict`` (which turns every exceeded limit, a slip beyond the tolerance,
a tip-over, a sliding wheel and every warning into an error), so that what
the user sees is kept. The checks run before (:func:`mobman.analysis.verdicts.analyse`);
this module only words them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mobman.analysis.contact import ContactResult, contact_summary
from mobman.analysis.limits import ActuatorCheck, limits_table
from mobman.analysis.verdicts import Verdict
from mobman.dynamics.inverse import TorqueResult
from mobman.errors import MobmanError
from mobman.files.scenario import Scenario
from mobman.robot.robot import Robot, transmission_notes


@dataclass(frozen=True)
class Summary:
    """The verdict on one motion and its text.

    Attributes:
        text: the whole summary as printed and written to summary.txt.
        verdict: what the text says (checks, slip, contact, warnings).
    """

    text: str
    verdict: Verdict

    @property
    def checks(self) -> tuple[ActuatorCheck, ...]:
        return self.verdict.checks

    @property
    def residual(self) -> float:
        return self.verdict.residual

    @property
    def residual_time(self) -> float:
        return self.verdict.residual_time

    @property
    def slip_tolerance(self) -> float:
        return self.verdict.slip_tolerance

    @property
    def warnings(self) -> tuple[str, ...]:
        return self.verdict.warnings

    @property
    def contact(self) -> ContactResult | None:
        return self.verdict.contact

    @property
    def slips(self) -> bool:
        return self.verdict.slips

    def strict_errors(self) -> list[MobmanError]:
        """What ``--strict`` refuses: :meth:`mobman.analysis.verdicts.Verdict.problems`."""
        return self.verdict.problems()

    def raise_for_strict(self) -> None:
        self.verdict.raise_for_strict()


def slip_verdict(residual: float, at: float, tolerance: float, skid_steer: bool = False) -> str:
    """The residual's line. ``skid_steer``: the residual is the ICR constraint's (its wheels slide by design)."""
    if skid_steer:
        what = "the ICR constraint v_y + x_ICR omega = 0 of the skid-steer model"
        if residual > tolerance:
            return (f"!! SLIPS: {what} is violated by {residual:.4g} m/s at t={at:.2f} s (tolerance {tolerance:g} "
                    "m/s): the platform would have to slide beyond the model's sideways sliding")  # fmt: skip
        return (f"{what} holds: largest residual {residual:.3g} m/s at t={at:.2f} s (tolerance {tolerance:g} m/s); "
                "the wheels slide sideways by design (the friction above)")  # fmt: skip
    if residual > tolerance:
        return (
            f"!! SLIPS: the no-slip constraint is violated by {residual:.4g} m/s at t={at:.2f} s "
            f"(tolerance {tolerance:g} m/s): the wheels would have to slide sideways"
        )
    return f"no slip: largest residual {residual:.3g} m/s at t={at:.2f} s (tolerance {tolerance:g} m/s)"


def is_skid_steer(verdict: Verdict) -> bool:
    """Is the verdict's robot a skid-steered base (its residual the ICR constraint's)?"""
    base = verdict.result.robot.base
    return base is not None and base.kind == "skid_steer"


def _values(names: Sequence[str], values: Any, unit: str) -> str:
    return ", ".join(f"{n} {v:g}" for n, v in zip(names, values) if v) or "none"


def joint_notes(robot: Robot, held: Sequence[tuple[str, float]] = ()) -> list[str]:
    """What the efforts assume about the joints: couplings, URDF damping and friction, held joints."""
    from mobman.robot.pinocchio_model import V_EPS

    lines = []
    for c in robot.couplings:
        lines.append(f"{c.follower} follows {c.leader} ({c.source}): q = {c.multiplier:g} q_{c.leader} "
                     f"{'+' if c.offset >= 0 else '-'} {abs(c.offset):g}; its effort is in tau_{c.leader}")  # fmt: skip
    rows = (*robot.base_actuators, *robot.driven_joints)
    damping, friction = robot.dissipation()
    if robot.joint_friction and (np.any(damping) or np.any(friction)):
        lines.append(f"joint friction from the URDF's <dynamics> is in the efforts: d v + f tanh(v / {V_EPS:g}); "
                     f"damping d [N m s/rad or N s/m]: {_values(rows, damping, '')}; friction f [N m or N]: "
                     f"{_values(rows, friction, '')}")  # fmt: skip
    elif not robot.joint_friction:
        lines.append("joint friction: turned off (joint_friction = false): the URDF's joint damping and friction "
                     "are not in the efforts")  # fmt: skip
    lines += transmission_notes(robot)
    if held:
        lines.append("joints the scenario does not move hold still at: "
                     + ", ".join(f"{n} {v:g}" for n, v in held))  # fmt: skip
    return lines


def given_limits_line(verdict: Verdict) -> list[str]:
    """The limits a scenario's ``[limits]`` gave, one line (none when every limit is the URDF's)."""
    robot = verdict.result.robot
    parts = []
    for name, given in robot.given_limits:
        units = robot.actuator_units(name)
        unit = {"lower": units.position, "upper": units.position, "velocity": units.velocity, "effort": units.effort}
        parts.append(f"{name} " + ", ".join(f"{k} {v:g} {unit[k]}" for k, v in given.items()))
    return [f"limits from the scenario's [limits] (the others are the URDF's): {'; '.join(parts)}"] if parts else []


def _payload_lines(robot: Robot) -> list[str]:
    """One line per payload the robot carries: its mass, its frame and its centre of mass there."""
    return [f"payload: {float(p['mass']):g} kg at frame {p['link']!r}"  # type: ignore[arg-type]
            f"{' (the end effector)' if p['link'] == robot.end_effector else ''}, its centre of mass at "
            f"{[float(c) for c in p['com']]} m in that frame" for p in robot.payloads]  # type: ignore[attr-defined]  # fmt: skip


def _base_lines(result: TorqueResult) -> list[str]:
    """Where F is and, on a base that is not a differential drive, the base and how its torques were chosen."""
    robot = result.robot
    if robot.is_differential or robot.base is None:
        return [f"reference point F: {robot.reference_offset + 0.0:.4f} m ahead of the wheel axle; "
                f"end effector: frame {robot.end_effector!r}", *_payload_lines(robot)]  # fmt: skip
    base = robot.base
    r = 0 if result.internal is None else result.internal.shape[2]
    moving = f"{r} internal torque direction(s)"
    choice = (f"the least-peak torques (redundancy = 'minimum_peak'; {moving} move nothing)"
              if robot.redundancy == "minimum_peak"
              else f"the minimum-norm torques (orthogonal to the {moving}, which move nothing)")  # fmt: skip
    redundant = "" if result.internal is None else f"; {len(base.actuated)} base motors, redundant: {choice}"
    return [
        f"base: {base.kind} ({base.rule}), {len(base.wheels)} wheels, Campion's (delta_m, delta_s) = "
        f"({base.mobility}, {base.steerability}){redundant}",
        f"reference point F: the root link's origin; end effector: frame {robot.end_effector!r}",
        *_payload_lines(robot),
        *(f"  {note}" for note in result.notes),
    ]


def motion_summary(verdict: Verdict, title: str, held: Sequence[tuple[str, float]] = ()) -> Summary:
    """The summary of a verdict; ``title`` is its first line; ``held``: the joints the motion holds still."""
    result = verdict.result
    robot, t = result.robot, result.motion.t
    k = int(np.argmax(np.abs(result.lam)))
    lines = [
        title,
        f"robot {robot.name} from {robot.source}; {len(t)} samples over {t[-1] - t[0]:g} s",
        *_base_lines(result),
        slip_verdict(verdict.residual, verdict.residual_time, verdict.slip_tolerance, is_skid_steer(verdict)),
        f"{'sideways constraint force' if robot.is_differential else 'ground force across the platform'} lambda: "
        f"peak {abs(result.lam[k]):.4g} N at t={t[k]:.2f} s",
        *(contact_summary(verdict.contact) if verdict.contact is not None else []),
        "",
        *given_limits_line(verdict),
        limits_table(list(verdict.checks)),
    ]
    notes = joint_notes(robot, held)
    if notes:
        lines += ["", *notes]
    if verdict.warnings:
        lines += ["", "warnings:", *(f"  - {w}" for w in verdict.warnings)]
    return Summary("\n".join(lines) + "\n", verdict)


def scenario_summary(scenario: Scenario, result: TorqueResult, warnings: Sequence[str]) -> Summary:
    """The summary of a scenario's torques (``mobman torques``): its verdict, ``warnings`` after the scenario's."""
    extra = list(warnings)
    for w in scenario.warnings:  # callers of 0.1 passed the scenario's warnings too
        if w in extra:
            extra.remove(w)
    return motion_summary(scenario.verdict(result, extra), f"mobman torques: scenario {scenario.source}", scenario.held)
