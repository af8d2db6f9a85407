"""The robot: its URDF, the Pinocchio model, wheels, kinematics, payloads and the paper's robot.

Its public names are imported when first used (:mod:`mobman._lazy`)."""

from mobman._lazy import exports

_NAMES = (
    "ANGULAR ActuatorLimits DISTANCE_TOL END_EFFECTOR_FRAME EXAMPLE_ROBOTS GivenLimits JOINT_KINDS LINEAR "
    "OFFSET_TOL PAPER PAPER_ARM_JOINTS PAPER_WHEEL_JOINTS PaperParameters REFERENCE_JOINT REFERENCE_LINK "
    "ROOT_JOINT ROOT_UNITS Robot SINGULAR_NOTE Units UrdfTree find_drive load_robot name_hint paper_urdf "
    "parse_tree planar_root_joint quiet_c_stderr robot_from_urdf robot_info wheel_names with_reference_link"
)
__getattr__, __dir__, __all__ = exports(__name__, {"mobman.robot.robot": _NAMES})
