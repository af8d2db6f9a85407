"""``mobman view``: the animation of any result file, its robot loaded through the file's sidecar."""

from __future__ import annotations

import numpy as np

from mobman.errors import ResultFileError, TrajectoryError
from mobman.files.results import ResultFile
from mobman.motion import check_times
from mobman.report.animation import animation_html
from mobman.report.pages import check_frames
from mobman.robot.kinematics import wheel_angles


def view_result(result: ResultFile, max_frames: int | None = None) -> str:
    """animation.html of a result file (as :func:`mobman.files.results.read_result` returns it).

    The coordinates come from the layout's columns (``x_F``, ``y_F``, ``phi``
    and the arm joints by their names); the wheel angles from ``theta_l``/
    ``theta_r``, or else from the trapezoidal integral of the wheel rates.
    """
    columns, source = result.columns, str(result.path)
    try:
        t = check_times(columns["t"])
    except TrajectoryError as exc:
        raise ResultFileError(f"{source}: {exc}") from None
    coords = result.layout.coordinates
    for name in coords:
        bad = np.flatnonzero(~np.isfinite(columns[name]))
        if bad.size:
            raise ResultFileError(f"{source}: {name} is not finite at t={t[bad[0]]} s")
    check_frames(float(t[-1] - t[0]), max_frames)
    q = np.column_stack([columns[c] for c in coords])
    stems = result.layout.base_stems  # theta_l, theta_r; or every wheel and steering joint of another base
    if all(s in columns for s in stems):
        wheel = np.column_stack([columns[s] for s in stems])
    elif all(f"{s}_dot" in columns for s in stems):
        rates = np.column_stack([columns[f"{s}_dot"] for s in stems])
        wheel = wheel_angles(t, rates)
    else:
        raise ResultFileError(
            f"{source} has neither wheel angles ({', '.join(stems)}) nor rates ({', '.join(s + '_dot' for s in stems)})"
        )
    if not np.all(np.isfinite(wheel)):
        raise ResultFileError(f"{source}: wheel angles or rates are not finite")
    zeros = np.zeros_like(q)
    robot = result.robot
    q_full, _, _ = robot.full_state(q, zeros, zeros, wheel, np.zeros_like(wheel), np.zeros_like(wheel))
    return animation_html(robot, t, q_full)
