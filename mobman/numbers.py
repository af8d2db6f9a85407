"""One conversion for every number a user gives (a file's value, a command-line option).

TOML and JSON integers have no size limit (``mu = 1`` followed by 400 zeros is a valid TOML integer) and
their floats may be ``inf`` or ``nan``; ``float()`` of such an integer raises ``OverflowError`` and a
non-finite value poisons everything computed from it. :func:`finite_number` refuses both, naming the key,
so that no caller converts a number on its own.
"""

from __future__ import annotations

import math
from typing import Any

from mobman.errors import MobmanError, shown


class NumberError(MobmanError, ValueError):
    """A value that should be a finite number is not (its message names the key and the value)."""


def _digits(value: int) -> str:
    """How many digits an integer has, without converting it to text (which Python limits to 4300 digits)."""
    return f"{math.floor(math.log10(abs(value))) + 1}" if value else "1"


def finite_number(
    value: Any,
    where: str,
    *,
    positive: bool = False,
    minimum: float | None = None,
    magnitude: float | None = None,
    error: type[Exception] = NumberError,
) -> float:
    """``value`` as a finite float, or ``error`` naming ``where`` and the value.

    Args:
        value: an int or float (bools are refused: ``true`` is not a number).
        where: the key or option it came from, e.g. ``"[ground] mu"`` or ``"--dt"``.
        positive: refuse zero and negative values.
        minimum: refuse values below this.
        magnitude: refuse values beyond this in magnitude (in the value's SI unit).
        error: the exception class to raise (a subclass of :class:`MobmanError` keeps the CLI's one line).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise error(f"{where} must be a number, got {type(value).__name__} {shown(value)}")
    if isinstance(value, int) and not isinstance(value, bool):
        try:
            number = float(value)
        except OverflowError:
            raise error(f"{where} must be finite, got an integer of {_digits(value)} digits") from None
    else:
        number = float(value)
    if not math.isfinite(number):
        raise error(f"{where} must be finite, got {number!r}")
    if magnitude is not None and abs(number) > magnitude:
        raise error(f"{where} is {shown(value)}: values beyond {magnitude:g} in magnitude are refused")
    if positive and not number > 0:
        raise error(f"{where} must be positive, got {shown(value)}")
    if minimum is not None and number < minimum:
        raise error(f"{where} must be at least {minimum:g}, got {shown(value)}")
    return number


def number_text(text: str, where: str = "", *, positive: bool = False, error: type[Exception] = NumberError) -> float:
    """A number written as text (a command-line option), checked as :func:`finite_number` checks values.

    ``where``: the option's name; empty when the caller names it already (argparse: "argument --dt: ...").
    """
    lead = f"{where} " if where else ""
    try:
        value = float(text)
    except ValueError:
        raise error(f"{lead}is not a number: {text[:40]!r}".lstrip()) from None
    if not math.isfinite(value):
        raise error(f"{lead}must be finite, got {text[:40]}")
    if positive and not value > 0:
        raise error(f"{lead}must be positive, got {text[:40]}")
    return value
