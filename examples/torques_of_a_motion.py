"""What TIAGo's motors must deliver while it drives an arc and raises its arm.

    python examples/torques_of_a_motion.py

The platform follows a unicycle motion (forward speed and turn rate: feasible by construction), the
shoulder a time-optimal soft motion, the torso a quintic; every other joint holds its position.
"""

from __future__ import annotations

import numpy as np

from mobman import JointMotions, load_robot, poly5, sample_motion, soft_motion, time_grid, torques
from mobman.motion import Hold
from mobman.trajectories import Unicycle

robot = load_robot("tiago_no_hand")
t = time_grid(4.0, 0.01)  # [s]
platform = Unicycle([0.0, 0.25, -0.03], [0.0, 0.15], robot.reference_offset, (0.0, 4.0))
parts = {
    "arm_1_joint": soft_motion(0.0, 0.8, jmax=2.0, amax=1.0, vmax=0.6),
    "torso_lift_joint": poly5(0.0, 4.0, (0.05, 0.0, 0.0), (0.15, 0.0, 0.0)),
}
joints = JointMotions([parts.get(name, Hold(0.0)) for name in robot.arm_joints])
result = torques(robot, sample_motion(platform, joints, t))

print(f"{'actuator':<22} {'peak |effort|':>14} {'at t [s]':>9} {'RMS':>9}")
for k, name in enumerate(robot.actuators):
    effort = np.abs(result.tau[:, k])
    unit = robot.actuator_units(name).effort
    print(f"{name:<22} {effort.max():>10.4f} {unit:<3} {t[effort.argmax()]:>9.2f} {np.sqrt(np.mean(effort**2)):>9.4f}")
residual, at = result.max_residual
print(f"largest no-slip residual |A(q) q_dot|: {residual:.2e} m/s at t={at:.2f} s")
print(f"largest sideways ground force on the wheels: {np.abs(result.lam).max():.2f} N")
