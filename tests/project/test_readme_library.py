"""The README's library example runs as written, and what it says about the result holds."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def test_readme_library_example_runs_and_its_claims_hold():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    match = re.search(r"<!-- library-example -->\s*```python\n(.+?)\n```", text, re.S)
    assert match is not None, "README.md has no library example"
    scope: dict[str, object] = {}
    exec(compile(match.group(1), "README.md (library example)", "exec"), scope)  # noqa: S102 - our own README
    result, robot = scope["result"], scope["robot"]
    n = len(robot.arm_joints)
    assert result.tau.shape == (len(result.motion.t), 2 + n) and result.lam.shape == (len(result.motion.t),)
    residual, _ = result.max_residual
    assert residual < 1e-12  # a unicycle platform is feasible by construction
    arm_1 = 3 + robot.arm_joints.index("arm_1_joint")
    assert abs(result.motion.q[-1, arm_1] - 0.8) < 1e-12  # the soft motion arrived
    assert np.all(np.isfinite(result.tau))
