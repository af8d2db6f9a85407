"""What ``mobman torques`` tells: verdicts, warnings and the limits table, as text and as data.

The same :class:`Summary` feeds stdout, ``summary.txt``, ``index.html`` and
``--strict`` (which turns every exceeded limit, a slip beyond the tolerance
and every warning into an error), so that what the user sees is kept.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mobman.analysis.contact import ContactError, analyse_contact, contact_columns, contact_summary
from mobman.analysis.limits import ActuatorCheck, check_limits, limits_table
from mobman.dynamics.inverse import TorqueResult
from mobman.errors import MobmanError, ScenarioError, SlipError


@dataclass(frozen=True)
class Summary:
    """Verdicts of one motion.

    Attributes:
        text: the whole summary as printed and written to summary.txt.
        checks: each actuator against its limits.
        residual, residual_time: the largest no-slip residual [m/s] and its time [s].
        slip_tolerance: [m/s]; slips: residual > slip_tolerance.
        warnings: one line each (also in ``text``).
    """

    text: str
    checks: tuple[ActuatorCheck, ...]
    residual: float
    residual_time: float
    slip_tolerance: float
    warnings: tuple[str, ...]
    contact: Any = None
    """The :class:`mobman.analysis.contact.ContactResult` of the motion, None when it could not be analysed."""

    @property
    def slips(self) -> bool:
        return self.residual > self.slip_tolerance

    def strict_errors(self) -> list[MobmanError]:
        """What ``--strict`` refuses: exceeded limits, slip, warnings."""
        errors: list[MobmanError] = [c.error() for c in self.checks if c.exceeded]
        if self.slips:
            errors.append(SlipError(self.residual, self.residual_time, self.slip_tolerance, ", --strict"))
        if self.contact is not None:
            errors.extend(ContactError(f"{v} (--strict)") for v in self.contact.violations())
        errors.extend(ScenarioError(f"{w} (--strict)") for w in self.warnings)
        return errors

    def raise_for_strict(self) -> None:
        errors = self.strict_errors()
        if errors:
            raise errors[0]


def slip_verdict(residual: float, at: float, tolerance: float) -> str:
    if residual > tolerance:
        return (
            f"!! SLIPS: the no-slip constraint is violated by {residual:.4g} m/s at t={at:.2f} s "
            f"(tolerance {tolerance:g} m/s): the wheels would have to slide sideways"
        )
    return f"no slip: largest residual {residual:.3g} m/s at t={at:.2f} s (tolerance {tolerance:g} m/s)"


def ground_contact(robot, result: TorqueResult, mu: float) -> tuple[Any, list[str]]:  # type: ignore[no-untyped-def]
    """The contact analysis of ``result`` (or None) and the warnings of why it is missing or incomplete."""
    try:
        contact = analyse_contact(robot, result, mu)
    except ContactError as exc:
        return None, [f"no ground-contact analysis: {exc}"]
    lifts = ~np.isfinite(contact.zmp).all(axis=1)
    if lifts.any():
        at = float(contact.t[int(np.argmax(lifts))])
        return None, [f"!! LIFTS OFF: the ground would have to pull the robot down at t={at:.2f} s; "
                      "no zero-moment point or loads there (no contact columns written)"]  # fmt: skip
    lifted = _lifted_wheel(contact)
    if lifted:
        return None, [lifted]
    columns, _ = contact_columns(contact)
    for name, values in columns.items():
        bad = ~np.isfinite(values)
        if bad.any():
            at = float(contact.t[int(np.argmax(bad))])
            return None, [f"!! {name} is not finite at t={at:.2f} s (a contact without load: the robot lifts off "
                          "a wheel or the ground cannot carry it); no contact columns written"]  # fmt: skip
    return contact, []


def _lifted_wheel(contact: Any) -> str:
    """The line for a drive wheel without load that must transmit traction ("" when none): its friction usage
    has no value there (traction over a zero or negative capacity)."""
    wheels = contact.normal[:, list(contact.geometry.drive)]
    bad = (wheels <= 0.0) & ~np.isfinite(contact.friction_usage)
    if not bad.any():
        return ""
    i, k = (int(v) for v in np.argwhere(bad)[0])
    side = ("left", "right")[k]
    return (f"!! A DRIVE WHEEL LIFTS: the {side} drive wheel's normal load is {wheels[i, k]:.4g} N at "
            f"t={contact.t[i]:.2f} s while it must transmit traction (the robot tips onto its casters); "
            "no contact columns written")  # fmt: skip


def _values(names: Sequence[str], values: Any, unit: str) -> str:
    return ", ".join(f"{n} {v:g}" for n, v in zip(names, values) if v) or "none"


def joint_notes(robot: Any, held: Sequence[tuple[str, float]] = ()) -> list[str]:
    """What the efforts assume about the joints: couplings, URDF damping and friction, held joints."""
    from mobman.robot.pinocchio_model import V_EPS

    lines = []
    for c in robot.couplings:
        lines.append(f"{c.follower} follows {c.leader} ({c.source}): q = {c.multiplier:g} q_{c.leader} "
                     f"{'+' if c.offset >= 0 else '-'} {abs(c.offset):g}; its effort is in tau_{c.leader}")  # fmt: skip
    rows = (robot.wheels[0].joint, robot.wheels[1].joint, *robot.driven_joints)
    damping, friction = robot.dissipation()
    if robot.joint_friction and (np.any(damping) or np.any(friction)):
        lines.append(f"joint friction from the URDF's <dynamics> is in the efforts: d v + f tanh(v / {V_EPS:g}); "
                     f"damping d [N m s/rad or N s/m]: {_values(rows, damping, '')}; friction f [N m or N]: "
                     f"{_values(rows, friction, '')}")  # fmt: skip
    elif not robot.joint_friction:
        lines.append("joint friction: turned off (joint_friction = false): the URDF's joint damping and friction "
                     "are not in the efforts")  # fmt: skip
    if held:
        lines.append("joints the scenario does not move hold still at: "
                     + ", ".join(f"{n} {v:g}" for n, v in held))  # fmt: skip
    return lines


def motion_summary(
    robot, result: TorqueResult, slip_tolerance: float, warnings: Sequence[str], title: str, mu: float | None = None,
    held: Sequence[tuple[str, float]] = (),
) -> Summary:  # type: ignore[no-untyped-def]
    """The summary of ``result`` for ``robot``; ``title`` is its first line; ``mu``: analyse the ground contact.

    ``held``: the joints the motion holds still, with their values (listed).
    """
    t = result.motion.t
    warnings = list(warnings)
    contact = None
    if mu is not None:
        contact, more = ground_contact(robot, result, mu)
        warnings = [*more, *warnings]
    residual, at = result.max_residual
    checks = tuple(check_limits(robot, result))
    k = int(np.argmax(np.abs(result.lam)))
    lines = [
        title,
        f"robot {robot.name} from {robot.source}; {len(t)} samples over {t[-1] - t[0]:g} s",
        f"reference point F: {robot.reference_offset + 0.0:.4f} m ahead of the wheel axle; "
        f"end effector: frame {robot.end_effector!r}",
        slip_verdict(residual, at, slip_tolerance),
        f"sideways constraint force lambda: peak {abs(result.lam[k]):.4g} N at t={t[k]:.2f} s",
        *(contact_summary(contact) if contact is not None else []),
        "",
        limits_table(list(checks)),
    ]
    notes = joint_notes(robot, held)
    if notes:
        lines += ["", *notes]
    if warnings:
        lines += ["", "warnings:", *(f"  - {w}" for w in warnings)]
    return Summary("\n".join(lines) + "\n", checks, residual, at, slip_tolerance, tuple(warnings), contact)


def scenario_summary(scenario, result: TorqueResult, warnings: Sequence[str]) -> Summary:  # type: ignore[no-untyped-def]
    """The summary of a scenario's torques (``mobman torques``)."""
    title = f"mobman torques: scenario {scenario.source}"
    return motion_summary(scenario.robot, result, scenario.slip_tolerance, warnings, title, scenario.mu,
                          scenario.held)  # fmt: skip
