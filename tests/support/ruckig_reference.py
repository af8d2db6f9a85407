"""ruckig, the independent reference the planners are held against (a test dependency only)."""

from __future__ import annotations

import numpy as np
import ruckig


def plan(p0, v0, a0, pf, vf, af, j, a, v):
    """ruckig's time-optimal trajectory for one axis (its Python per-call API)."""
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [p0], [v0], [a0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [pf], [vf], [af]
    inp.max_jerk, inp.max_acceleration, inp.max_velocity = [j], [a], [v]
    traj = ruckig.Trajectory(1)
    result = ruckig.Ruckig(1).calculate(inp, traj)
    assert result == ruckig.Result.Working, result
    return traj


def duration(*args) -> float:
    return plan(*args).duration


def reachable(v0, a0, vf, af, j, v) -> bool:
    """Boundary states that neither overshoot V on braking nor need to exceed it on arrival."""
    return bool(np.abs(v0 + a0 * np.abs(a0) / (2 * j)) <= v and np.abs(vf - af * np.abs(af) / (2 * j)) <= v)
