"""Tolerances that more than one part of mobman judges by: each defined here once, by name.

Light on purpose (no NumPy, no Pinocchio): result files, scenarios, verdicts and replays all read it.
"""

SLIP_TOLERANCE = 1e-9
"""Largest no-slip residual A(q) q_dot [m/s] of a motion that does not slip: a scenario's default
``[check] slip_tolerance``, the paper's study's, and what a replay assumes of a result file that does not
record another."""
CUT_OFF_TOL = 1e-9
"""A joint profile that ends more than this [s] after the motion's last sample is cut off (and samples that
start this much after 0, or end this much before the last sample, do not cover the motion)."""
