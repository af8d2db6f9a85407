"""Load a robot from its URDF file and see what mobman found in it.

    python examples/load_a_urdf.py [PATH.urdf]

Without an argument it loads the paper's robot from urdf/paper_robot.urdf, as a user's own file would be
loaded: the wheels, their radius and track, the reference point and every joint come from the file.
"""

from __future__ import annotations

import sys
from pathlib import Path

from mobman import load_robot
from mobman.robot import robot_info

path = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / "urdf" / "paper_robot.urdf"
robot = load_robot(path)  # a path loads the URDF as it is (load_robot() alone gives the paper's parameters)
print(robot_info(robot))
print("actuators:", ", ".join(robot.actuators))
