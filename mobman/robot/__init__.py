"""The robot: its URDF, the Pinocchio model, wheels, kinematics, payloads and the paper's robot.

The names below keep ``from mobman.robot import ...`` of 0.1 working; they are
imported when first used (PEP 562).
"""

from mobman._lazy import exports

_EXPORTS = {
    "ANGULAR": "mobman.robot.robot",
    "ActuatorLimits": "mobman.robot.robot",
    "DISTANCE_TOL": "mobman.robot.robot",
    "END_EFFECTOR_FRAME": "mobman.robot.robot",
    "EXAMPLE_ROBOTS": "mobman.robot.robot",
    "JOINT_KINDS": "mobman.robot.robot",
    "LINEAR": "mobman.robot.robot",
    "OFFSET_TOL": "mobman.robot.robot",
    "PAPER": "mobman.robot.robot",
    "PAPER_ARM_JOINTS": "mobman.robot.robot",
    "PAPER_WHEEL_JOINTS": "mobman.robot.robot",
    "PaperParameters": "mobman.robot.robot",
    "REFERENCE_JOINT": "mobman.robot.robot",
    "REFERENCE_LINK": "mobman.robot.robot",
    "ROOT_JOINT": "mobman.robot.robot",
    "ROOT_UNITS": "mobman.robot.robot",
    "Robot": "mobman.robot.robot",
    "RobotError": "mobman.robot.robot",
    "SINGULAR_NOTE": "mobman.robot.robot",
    "Units": "mobman.robot.robot",
    "UrdfTree": "mobman.robot.robot",
    "find_drive": "mobman.robot.robot",
    "load_robot": "mobman.robot.robot",
    "name_hint": "mobman.robot.robot",
    "paper_urdf": "mobman.robot.robot",
    "parse_tree": "mobman.robot.robot",
    "planar_root_joint": "mobman.robot.robot",
    "quiet_c_stderr": "mobman.robot.robot",
    "robot_from_urdf": "mobman.robot.robot",
    "robot_info": "mobman.robot.robot",
    "shown": "mobman.robot.robot",
    "wheel_names": "mobman.robot.robot",
    "with_reference_link": "mobman.robot.robot",
}

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
