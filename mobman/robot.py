"""Load a robot: a URDF into Pinocchio with a planar root joint.

The root joint is a composite of a prismatic joint along world x, one along
world y and a revolute joint about z, so that its three coordinates and
velocities are the world-frame (x, y, phi) of ``base_link`` and their time
derivatives (nq = nv = 3). For the paper's robot ``base_link`` sits at F,
the arm mount point: the first three coordinates are the paper's
(x_F, y_F, phi).

Two models are built:

- ``model``: every joint of the URDF, the wheels included (continuous
  joints: nq = 2 as (cos, sin), nv = 1). This is formulation (b), whose
  no-slip constraints come from the wheel geometry.
- ``reduced_model``: the wheels locked, so that q = [x_F, y_F, phi,
  theta_1, theta_2] exactly, the paper's coordinates (formulation (a)).
  With massless wheels the two models have the same dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from constraints import Wheel
from mobman.description import paper_urdf
from mobman.errors import RobotError
from mobman.parameters import PAPER, PaperParameters

ROOT_JOINT = "root_joint"
PAPER_ARM_JOINTS = ("joint_1", "joint_2")
PAPER_WHEEL_JOINTS = ("wheel_left_joint", "wheel_right_joint")
END_EFFECTOR_FRAME = "end_effector"


def planar_root_joint() -> pin.JointModelComposite:
    """Root joint with world-frame coordinates (x, y, phi): PX + PY + RZ."""
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    return root


@dataclass(frozen=True)
class Robot:
    """A differential-drive mobile manipulator loaded into Pinocchio.

    Attributes:
        name: the URDF's robot name.
        urdf: the URDF text.
        model: all joints, wheels included (formulation (b)).
        reduced_model: wheels locked; q = [x, y, phi, arm joints...] (formulation (a)).
        wheels: left then right driven wheel (joint name, radius [m]).
        track: distance between the wheel contact points b [m].
        reference_offset: l_G, how far ``base_link`` lies ahead of the wheel axle [m].
        arm_joints: the arm's joint names, in model order.
        end_effector: name of the end-effector frame.
        params: the paper's parameters when this is the paper's robot.
    """

    name: str
    urdf: str
    model: pin.Model
    reduced_model: pin.Model
    wheels: tuple[Wheel, Wheel]
    track: float
    reference_offset: float
    arm_joints: tuple[str, ...]
    end_effector: str
    params: PaperParameters | None = None

    @property
    def actuators(self) -> tuple[str, ...]:
        """Actuator names: left wheel, right wheel, then the arm joints."""
        return (self.wheels[0].joint, self.wheels[1].joint, *self.arm_joints)

    def full_state(
        self,
        q: NDArray[np.float64],
        v: NDArray[np.float64],
        a: NDArray[np.float64],
        wheel_angle: NDArray[np.float64],
        wheel_rate: NDArray[np.float64],
        wheel_acc: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Map reduced states (N, 3 + n_arm) and wheel states (N, 2) to ``model``'s (q, v, a)."""
        n = q.shape[0]
        qf = np.empty((n, self.model.nq))
        vf = np.empty((n, self.model.nv))
        af = np.empty((n, self.model.nv))
        qf[:, :3], vf[:, :3], af[:, :3] = q[:, :3], v[:, :3], a[:, :3]  # the root joint comes first in both
        for name in self.arm_joints:
            src = self.reduced_model.joints[self.reduced_model.getJointId(name)]
            dst = self.model.joints[self.model.getJointId(name)]
            qf[:, dst.idx_q], vf[:, dst.idx_v], af[:, dst.idx_v] = q[:, src.idx_q], v[:, src.idx_v], a[:, src.idx_v]
        for side, wheel in enumerate(self.wheels):
            j = self.model.joints[self.model.getJointId(wheel.joint)]
            qf[:, j.idx_q] = np.cos(wheel_angle[:, side])
            qf[:, j.idx_q + 1] = np.sin(wheel_angle[:, side])
            vf[:, j.idx_v] = wheel_rate[:, side]
            af[:, j.idx_v] = wheel_acc[:, side]
        return qf, vf, af


def _build(urdf: str) -> pin.Model:
    try:
        return pin.buildModelFromXML(urdf, planar_root_joint(), ROOT_JOINT)
    except (RuntimeError, ValueError) as exc:
        raise RobotError(f"URDF does not load into Pinocchio: {str(exc).splitlines()[0]}") from exc


def load_robot(params: PaperParameters = PAPER) -> Robot:
    """The paper's robot (Tables 1 and 2), built from :func:`mobman.description.paper_urdf`.

    The text is identical to the committed ``urdf/paper_robot.urdf`` for the
    default parameters (a test checks it).
    """
    urdf = paper_urdf(params)
    model = _build(urdf)
    wheel_ids = [model.getJointId(name) for name in PAPER_WHEEL_JOINTS]
    reduced = pin.buildReducedModel(model, wheel_ids, pin.neutral(model))
    if reduced.nq != 3 + len(PAPER_ARM_JOINTS) or reduced.nv != reduced.nq:
        raise RobotError(f"reduced model has nq={reduced.nq}, nv={reduced.nv}; expected 5 and 5")
    wheels = (Wheel(PAPER_WHEEL_JOINTS[0], params.r), Wheel(PAPER_WHEEL_JOINTS[1], params.r))
    return Robot(
        name="paper_mobile_manipulator",
        urdf=urdf,
        model=model,
        reduced_model=reduced,
        wheels=wheels,
        track=params.b,
        reference_offset=params.l_G,
        arm_joints=PAPER_ARM_JOINTS,
        end_effector=END_EFFECTOR_FRAME,
        params=params,
    )
