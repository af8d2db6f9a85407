"""The paper's study: its robot, both trajectories, the torques, the figures and the pages of ``mobman paper``."""
