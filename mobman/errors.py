"""Exceptions and warnings of mobman: every failure a user can cause, in one place.

Every error a user can cause derives from :class:`MobmanError`; the CLI
prints its message on one line and exits with status 2. Errors that stand
for a measured failure carry their values as attributes (the actuator, the
value, the limit, the time), so that a program can act on them without
parsing the message. Errors of the generic constraint layer
(:class:`constraints.ConstraintError`) are translated at mobman's boundary
into :class:`DynamicsError` with the context of the motion.
"""

from __future__ import annotations

MAX_SHOWN = 80
"""Values echoed in messages are cut to this many characters."""


def shown(value: object) -> str:
    """``repr(value)``, cut to about :data:`MAX_SHOWN` characters (a 1 MB value is not echoed whole): its start and
    its end, where a path keeps its file name."""
    text = repr(value)
    if len(text) <= MAX_SHOWN:
        return text
    half = (MAX_SHOWN - 20) // 2
    return f"{text[:half]}...{text[-half:]} ({len(text)} characters)"


class MobmanError(Exception):
    """Base class of mobman's errors."""


class RobotError(MobmanError, ValueError):
    """A robot description cannot be used (does not parse, lacks wheels...)."""


class SingularKinematicsError(MobmanError, ValueError):
    """The platform kinematics are singular (the reference point is on the wheel axle)."""


class TrajectoryError(MobmanError, ValueError):
    """A trajectory cannot be planned or sampled as asked (bad limits, times, shapes)."""


class ScenarioError(MobmanError, ValueError):
    """A scenario file cannot be used; the message names the key and the value."""


class ResultFileError(MobmanError, ValueError):
    """A result file (CSV and its JSON sidecar) cannot be read or does not fit its robot."""


class DynamicsError(MobmanError, ValueError):
    """The dynamics cannot be solved for this motion (shapes, a singular actuation)."""


class SimulationError(MobmanError):
    """A forward simulation failed or would not finish within its budget."""


class BudgetError(MobmanError, ValueError):
    """The work asked for exceeds a budget set before it starts.

    Attributes: what (e.g. "samples"), needed, limit, option (how to raise the limit).
    """

    def __init__(self, what: str, needed: float, limit: float, option: str) -> None:
        self.what, self.needed, self.limit, self.option = what, needed, limit, option
        super().__init__(f"this needs {needed:.4g} {what}, more than the limit of {limit:.4g} (raise it with {option})")


class NonFiniteError(MobmanError, ArithmeticError):
    """A computed quantity is NaN or infinite. Attributes: quantity, time [s]."""

    def __init__(self, quantity: str, time: float, cause: str) -> None:
        self.quantity, self.time = quantity, time
        super().__init__(f"{quantity} is not finite at t={time:.6g} s ({cause})")


class SlipError(MobmanError):
    """A motion violates the no-slip constraint beyond the allowed tolerance.

    Attributes: residual [m/s], time [s], tolerance [m/s].
    """

    def __init__(self, residual: float, time: float, tolerance: float, hint: str = "") -> None:
        self.residual, self.time, self.tolerance = residual, time, tolerance
        super().__init__(
            f"the motion violates the no-slip constraint by {residual:.4g} m/s at t={time:.2f} s "
            f"(tolerance {tolerance:g} m/s{hint})"
        )


def limit_words(source: str) -> str:
    """How a message names an actuator's limit from ``source`` (:meth:`mobman.robot.ActuatorLimits.source`):
    "its URDF limit", or "its limit from [limits]" (a scenario's table)."""
    return "its URDF limit" if source == "URDF" else f"its limit from {source}"


class LimitError(MobmanError):
    """An actuator exceeds a limit. Attributes: actuator, quantity, value, limit, time [s], source.

    ``source``: "URDF", or "[limits]" for a limit a scenario's ``[limits]`` table gives.
    """

    def __init__(
        self, actuator: str, quantity: str, value: float, limit: float, time: float, unit: str = "",
        source: str = "URDF",
    ) -> None:  # fmt: skip
        self.actuator, self.quantity, self.value, self.limit, self.time = actuator, quantity, value, limit, time
        self.source = source
        u = f" {unit}" if unit else ""
        which = limit_words(source)
        relation = "<" if quantity == "position" and value < limit else ">"
        super().__init__(
            f"{actuator} exceeds {which}: {quantity} {value:.4g} {relation} {limit:.4g}{u} at t={time:.2f} s (--strict)"
        )


class ViewerError(MobmanError, ValueError):
    """The robot or an overlay cannot be drawn (a geometry the viewer does not know, bad overlay data)."""


class DependencyError(MobmanError, ImportError):
    """An optional dependency of a command is missing (the message says what to install)."""


class OutputError(MobmanError, OSError):
    """An output file or directory cannot be written."""


class MobmanWarning(UserWarning):
    """Warnings of mobman (for example, a motion that makes the wheels slip)."""


class SlipWarning(MobmanWarning):
    """The platform motion needs the wheels to slip sideways."""
