"""Joint damping and friction read straight from a URDF's text, for power balances that include them.

Independent of mobman's loader: the values come from the ``<dynamics>`` elements with xml.etree, and the
dissipated power is the closed form sum_j (d_j v_j^2 + f_j v_j tanh(v_j / V_EPS)) [W].
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from mobman.robot.pinocchio_model import V_EPS


def urdf_dynamics(urdf: str) -> dict[str, tuple[float, float]]:
    """(damping, friction) of every joint with a ``<dynamics>`` element."""
    out = {}
    for joint in ET.fromstring(urdf).findall("joint"):
        element = joint.find("dynamics")
        if element is not None:
            out[joint.get("name")] = (float(element.get("damping", 0.0)), float(element.get("friction", 0.0)))
    return out


def dissipated_power(robot, joints, rates) -> np.ndarray:
    """Power [W] the joints' damping and friction take at ``rates`` (N, len(joints)) [rad/s or m/s]."""
    values = urdf_dynamics(robot.urdf)
    total = np.zeros(len(rates))
    for k, name in enumerate(joints):
        d, f = values.get(name, (0.0, 0.0))
        v = rates[:, k]
        total += d * v * v + f * v * np.tanh(v / V_EPS)
    return total
