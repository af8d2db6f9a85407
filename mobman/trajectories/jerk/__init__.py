"""The time-optimal jerk-bounded 1-DoF planner: one kernel on floats, its batch, its compilation."""
