"""One verdict per motion: what exceeds a limit, slips, tips, slides or is cut off, and every warning.

:func:`analyse` runs the checks of a :class:`mobman.dynamics.TorqueResult` (which carries its robot): each
actuator against its limits (:func:`mobman.analysis.limits.check_limits`), the no-slip residual against a tolerance,
the ground contact (:func:`mobman.analysis.contact.analyse_contact`: tip-over, friction, lift-off) and the profiles
that could not reach their goal within the motion (:class:`CutOff`). Its :class:`Verdict` is what every
caller reads: the text summary (:mod:`mobman.report.summary`), ``mobman torques --strict``, ``mobman retime``
and the rows of ``mobman sweep`` (ok exactly when ``--strict`` would accept the case).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mobman.analysis.contact import ContactError, ContactGeometry, ContactResult, analyse_contact, contact_columns
from mobman.analysis.limits import ActuatorCheck, check_limits
from mobman.dynamics.inverse import TorqueResult
from mobman.errors import MobmanError, ScenarioError, SlipError
from mobman.tolerances import CUT_OFF_TOL as CUT_OFF_TOL  # re-exported: the verdicts' tolerances
from mobman.tolerances import SLIP_TOLERANCE


@dataclass(frozen=True)
class CutOff:
    """A joint's (or the platform's) planned profile that ends after the motion does: it never reaches its goal.

    Attributes: joint (the URDF joint, or "platform"); ends: when the profile ends [s]; duration: the
    motion's [s]; where: the scenario table it comes from (default ``joints.<joint>``).
    """

    joint: str
    ends: float
    duration: float
    where: str = ""

    @property
    def text(self) -> str:
        return (
            f"{self.where or f'joints.{self.joint}'}: its motion lasts until t={self.ends:.4g} s, beyond the "
            f"scenario's {self.duration:g} s: it is cut off"
        )


@dataclass(frozen=True)
class Verdict:
    """Everything that is wrong with a motion, or nothing.

    Attributes:
        result: the efforts judged (its robot's limits are the ones checked).
        checks: each actuator against its limits.
        residual, residual_time: the largest no-slip residual [m/s] and its time [s].
        slip_tolerance: [m/s]; the motion slips where residual > slip_tolerance.
        contact: the ground-contact analysis, None when it was not asked for or is not possible (then
            ``warnings`` says why: no support polygon, the robot lifts off, a load it cannot carry).
        cut_off: the joint profiles the motion cuts off (their sentences are among ``warnings`` too).
        warnings: one line each: why the contact analysis is missing, then the ones given to :func:`analyse`.
    """

    result: TorqueResult
    checks: tuple[ActuatorCheck, ...]
    residual: float
    residual_time: float
    slip_tolerance: float
    contact: ContactResult | None
    cut_off: tuple[CutOff, ...]
    warnings: tuple[str, ...]

    @property
    def exceeded(self) -> tuple[ActuatorCheck, ...]:
        """The actuators beyond an effort, speed or position limit."""
        return tuple(c for c in self.checks if c.exceeded)

    @property
    def slips(self) -> bool:
        return self.residual > self.slip_tolerance

    @property
    def tips(self) -> bool:
        return self.contact is not None and self.contact.tips

    @property
    def slides(self) -> bool:
        return self.contact is not None and self.contact.slides

    def slip_error(self) -> SlipError:
        return SlipError(self.residual, self.residual_time, self.slip_tolerance, ", --strict")

    def problems(self) -> list[MobmanError]:
        """What ``--strict`` refuses, in this order: exceeded limits, slip, tip-over and sliding, warnings."""
        errors: list[MobmanError] = [c.error() for c in self.exceeded]
        if self.slips:
            errors.append(self.slip_error())
        if self.contact is not None:
            errors.extend(ContactError(f"{v} (--strict)") for v in self.contact.violations())
        errors.extend(ScenarioError(f"{w} (--strict)") for w in self.warnings)
        return errors

    @property
    def ok(self) -> bool:
        """Nothing exceeds, slips, tips, slides or is cut off, and nothing was warned."""
        return not self.problems()

    def raise_for_strict(self) -> None:
        """The first of :meth:`problems` as an error (``--strict``)."""
        errors = self.problems()
        if errors:
            raise errors[0]


def ground_contact(
    result: TorqueResult, mu: float, geometry: ContactGeometry | None = None
) -> tuple[ContactResult | None, list[str]]:
    """The contact analysis of ``result`` (or None) and the warnings of why it is missing or incomplete.

    ``geometry``: the robot's contacts when already known (a sweep computes them once per robot).
    """
    try:
        contact = analyse_contact(result.robot, result, mu, geometry=geometry)
    except ContactError as exc:
        return None, [f"no ground-contact analysis: {exc}"]
    notes = list(contact.geometry.notes)  # what the contacts may miss, said whatever the analysis finds
    lifts = ~np.isfinite(contact.zmp).all(axis=1)
    if lifts.any():
        at = float(contact.t[int(np.argmax(lifts))])
        return None, [f"!! LIFTS OFF: the ground would have to pull the robot down at t={at:.2f} s; "
                      "no zero-moment point or loads there (no contact columns written)", *notes]  # fmt: skip
    lifted = _lifted_wheel(contact)
    if lifted:
        return None, [lifted, *notes]
    columns, _ = contact_columns(contact)
    for name, values in columns.items():
        bad = ~np.isfinite(values)
        if bad.any():
            at = float(contact.t[int(np.argmax(bad))])
            return None, [f"!! {name} is not finite at t={at:.2f} s (a contact without load: the robot lifts off "
                          "a wheel or the ground cannot carry it); no contact columns written", *notes]  # fmt: skip
    return contact, notes


def _lifted_wheel(contact: ContactResult) -> str:
    """The line for a wheel without load that must transmit traction ("" when none): its friction usage
    has no value there (traction over a zero or negative capacity)."""
    wheels = contact.normal[:, list(contact.geometry.drive)]
    bad = (wheels <= 0.0) & ~np.isfinite(contact.friction_usage)
    if not bad.any():
        return ""
    i, k = (int(v) for v in np.argwhere(bad)[0])
    margin = float(contact.tip_margin[i])
    if margin < 0:
        why = f"the robot tips: its ZMP lies {-margin:.4g} m outside the support polygon"
    elif contact.differential:
        why = "the robot tips onto its casters"
    else:
        why = "the minimum-norm loads would pull it down: the base rocks onto its other wheels"
    name = contact.wheel_name(k)
    whose = f"the {name}'s normal load" if contact.differential else f"the normal load of the {name}"
    return (f"!! A {'DRIVE ' if contact.differential else ''}WHEEL LIFTS: {whose} is "
            f"{wheels[i, k]:.4g} N at t={contact.t[i]:.2f} s while it must transmit traction ({why}); "
            "no contact columns written")  # fmt: skip


def analyse(
    result: TorqueResult,
    *,
    slip_tolerance: float = SLIP_TOLERANCE,
    mu: float | None = None,
    cut_off: Sequence[CutOff] = (),
    warnings: Sequence[str] = (),
    geometry: ContactGeometry | None = None,
) -> Verdict:
    """The verdict on ``result``.

    Args:
        slip_tolerance: the largest no-slip residual that is no slip [m/s].
        mu: the drive wheels' friction coefficient [-]; None: no ground-contact analysis.
        cut_off: the joint profiles the motion cuts off (a scenario knows them).
        warnings: what else was said about the motion (a scenario's, the library's), one line each.
        geometry: the robot's ground contacts when already known (default: found from the robot).
    """
    contact, notes = (None, []) if mu is None else ground_contact(result, mu, geometry)
    residual, at = result.max_residual
    return Verdict(
        result, tuple(check_limits(result)), residual, at, float(slip_tolerance), contact, tuple(cut_off),
        (*notes, *warnings),
    )  # fmt: skip
