"""What ``mobman torques`` tells: a :class:`mobman.analysis.verdicts.Verdict` as text.

The same :class:`Summary` feeds stdout, ``summary.txt``, ``index.html`` and
``--strict`` (which turns every exceeded limit, a slip beyond the tolerance,
a tip-over, a sliding wheel and every warning into an error), so that what
the user sees is kept. The checks run before (:func:`mobman.analysis.verdicts.analyse`);
this module only words them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mobman.analysis.contact import ContactResult, contact_summary
from mobman.analysis.limits import ActuatorCheck, limits_table
from mobman.analysis.verdicts import Verdict
from mobman.errors import MobmanError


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


def slip_verdict(residual: float, at: float, tolerance: float) -> str:
    if residual > tolerance:
        return (
            f"!! SLIPS: the no-slip constraint is violated by {residual:.4g} m/s at t={at:.2f} s "
            f"(tolerance {tolerance:g} m/s): the wheels would have to slide sideways"
        )
    return f"no slip: largest residual {residual:.3g} m/s at t={at:.2f} s (tolerance {tolerance:g} m/s)"


def given_limits_line(verdict: Verdict) -> list[str]:
    """The limits a scenario's ``[limits]`` gave, one line (none when every limit is the URDF's)."""
    robot = verdict.result.robot
    parts = []
    for name, given in robot.given_limits:
        units = robot.actuator_units(name)
        unit = {"lower": units.position, "upper": units.position, "velocity": units.velocity, "effort": units.effort}
        parts.append(f"{name} " + ", ".join(f"{k} {v:g} {unit[k]}" for k, v in given.items()))
    return [f"limits from the scenario's [limits] (the others are the URDF's): {'; '.join(parts)}"] if parts else []


def motion_summary(verdict: Verdict, title: str) -> Summary:
    """The summary of a verdict; ``title`` is its first line."""
    result = verdict.result
    robot, t = result.robot, result.motion.t
    k = int(np.argmax(np.abs(result.lam)))
    lines = [
        title,
        f"robot {robot.name} from {robot.source}; {len(t)} samples over {t[-1] - t[0]:g} s",
        f"reference point F: {robot.reference_offset + 0.0:.4f} m ahead of the wheel axle; "
        f"end effector: frame {robot.end_effector!r}",
        slip_verdict(verdict.residual, verdict.residual_time, verdict.slip_tolerance),
        f"sideways constraint force lambda: peak {abs(result.lam[k]):.4g} N at t={t[k]:.2f} s",
        *(contact_summary(verdict.contact) if verdict.contact is not None else []),
        "",
        *given_limits_line(verdict),
        limits_table(list(verdict.checks)),
    ]
    if verdict.warnings:
        lines += ["", "warnings:", *(f"  - {w}" for w in verdict.warnings)]
    return Summary("\n".join(lines) + "\n", verdict)
