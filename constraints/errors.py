"""Exceptions of the constraint layer."""

from __future__ import annotations


class ConstraintError(Exception):
    """Base class of every error raised by :mod:`constraints`."""


class ShapeError(ConstraintError, ValueError):
    """An array has the wrong shape or holds non-finite values."""


class ModelError(ConstraintError, ValueError):
    """A Pinocchio model lacks what a constraint needs (a joint, a frame)."""
