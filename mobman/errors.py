"""Exceptions and warnings of mobman.

Every error a user can cause derives from :class:`MobmanError`; the CLI
prints its message on one line and exits non-zero.
"""

from __future__ import annotations


class MobmanError(Exception):
    """Base class of mobman's errors."""


class RobotError(MobmanError, ValueError):
    """A robot description cannot be used (does not parse, lacks wheels...)."""


class SingularKinematicsError(MobmanError, ValueError):
    """The platform kinematics are singular (the reference point is on the wheel axle)."""


class TrajectoryError(MobmanError, ValueError):
    """A trajectory cannot be planned or sampled as asked (bad limits, times, shapes)."""


class SlipError(MobmanError):
    """A motion violates the no-slip constraint beyond the allowed tolerance."""


class OutputError(MobmanError, OSError):
    """An output file or directory cannot be written."""


class MobmanWarning(UserWarning):
    """Warnings of mobman (for example, a motion that makes the wheels slip)."""
