"""Memory budgets in bytes: a command's peak is estimated from its sizes before the work, and refused over a limit.

The sample budget (``--max-samples``) bounds counts; what a machine runs out of is bytes, and a sample of a
15-joint robot costs a few kilobytes in the batched dynamics (stacks of (nv, nv) matrices) where one of the
paper's robot costs less than half that. So each command estimates its peak from its sizes (samples x joints,
samples x columns) with :func:`motion_bytes` or its own count, and :func:`check` refuses beyond :func:`limit`
(default :data:`MAX_MEMORY`, ``--max-memory``), naming the option, before anything is allocated.
"""

from __future__ import annotations

import re

from mobman.errors import BudgetError

MAX_MEMORY = 2 * 1024**3
"""The default budget [bytes]: the machine this was measured on has 24 GB shared by many processes."""
PER_SAMPLE_DOUBLES = 350
"""Doubles per sample of a motion's dynamics beyond the (nv, nv) stacks: columns, contact analysis, summary."""
PER_SAMPLE_MATRICES = 2
"""(nv, nv) matrices per sample held at the peak (mass matrix and its factor or null-space projection)."""
MARGIN = 1.25
"""Safety factor on the estimate. Measured peaks (max RSS less the imports) per sample: 3.5 kB for the paper's
robot (nv = 7), 6.2 kB for TIAGo without its hand (nv = 15); the estimate gives 4.0 and 5.6 kB before the margin."""

_limit: int | None = None


def set_limit(limit: int | None) -> None:
    """Set the budget of this process [bytes] (None: :data:`MAX_MEMORY`); the CLI's ``--max-memory``."""
    global _limit
    _limit = limit


def limit() -> int:
    """The budget in force [bytes]."""
    return MAX_MEMORY if _limit is None else _limit


def check(needed: float, what: str) -> None:
    """A :class:`BudgetError` when ``needed`` [bytes] exceeds the budget; ``what`` says for what."""
    if needed > limit():
        raise BudgetError(f"bytes of memory ({what})", needed, limit(), "--max-memory")


def motion_bytes(samples: int, nv: int) -> float:
    """Estimated peak [bytes] of the dynamics of a motion of ``samples`` samples for a model of ``nv`` velocities."""
    return MARGIN * 8.0 * samples * (PER_SAMPLE_DOUBLES + PER_SAMPLE_MATRICES * nv * nv)


def check_motion(samples: int, nv: int, what: str) -> None:
    """:func:`check` of :func:`motion_bytes`."""
    check(motion_bytes(samples, nv), f"{samples} samples of {what}")


RETIME_DENSE_POINTS = 10
"""Dense points per grid point of a retiming (:data:`mobman.retime.between.DENSE`), where its rows are held."""
RETIME_PER_NV2 = 13
"""Doubles per dense point and per nv^2 held by a retiming (path coefficients, rows, ground matrices). Measured
peaks (max RSS, grids of 2000 and 8000 points): 22.7 kB per dense point for TIAGo without its hand (nv = 15),
3.3 kB for the paper's robot (nv = 7); the estimate gives 23.4 and 5.1 kB before the margin."""
SPLINE_DOUBLES = 40
"""Doubles per sample of a spline through a CSV joint's samples (the factored system, its knots and
coefficients, its three derivatives): measured 160 B per sample interpolating, 310 B smoothing."""
CSV_COPIES = 2
"""Copies of a CSV's table held while it is read (the parser's growing buffer and the table)."""


def retime_grid_bytes(grid: int, nv: int) -> float:
    """Estimated peak [bytes] of a retiming on ``grid`` points of a model of ``nv`` velocities."""
    return MARGIN * 8.0 * RETIME_DENSE_POINTS * grid * RETIME_PER_NV2 * nv * nv


def spline_bytes(samples: int) -> float:
    """Estimated peak [bytes] of a spline through ``samples`` samples."""
    return MARGIN * 8.0 * SPLINE_DOUBLES * samples


def table_bytes(rows: int, columns: int) -> float:
    """Estimated peak [bytes] of reading a CSV table of ``rows`` rows and ``columns`` columns."""
    return MARGIN * 8.0 * CSV_COPIES * rows * columns


TABLE_CELL_BYTES = 140
"""Bytes per cell of a sweep's table at its peak (the rows as dicts of Python objects, the columns, the Arrow
table): measured 133 to 141 B for 10^5 to 2 x 10^5 cases of 27 to 67 columns."""


def table_cell_bytes(rows: int, columns: int) -> float:
    """Estimated peak [bytes] of a sweep's table of ``rows`` cases and ``columns`` columns."""
    return MARGIN * TABLE_CELL_BYTES * rows * columns


_SIZE = re.compile(r"^\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*([kKMGT]?)i?[bB]?\s*$")
_UNITS = {"": 1, "k": 1024, "K": 1024, "M": 1024**2, "G": 1024**3, "T": 1024**4}


def parse_size(text: str) -> int:
    """``"2G"``, ``"500M"``, ``"1.5e9"`` as bytes (powers of 1024 for the letters); ValueError otherwise."""
    match = _SIZE.match(text)
    if not match:
        raise ValueError(f"not a size: {text[:40]!r} (give bytes, or a number with K, M, G or T)")
    value = float(match.group(1)) * _UNITS[match.group(2)]
    if not 1 <= value < 2**63:
        raise ValueError(f"a size must be at least 1 byte and below 2^63, got {text[:40]}")
    return int(value)
