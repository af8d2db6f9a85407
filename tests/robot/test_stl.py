"""STL meshes read with numpy give trimesh's vertices, element for element (trimesh is the reference here)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mobman.robot.stl import merged_vertices, stl_vertices

trimesh = pytest.importorskip("trimesh")  # a dependency of yourdfpy, always installed with mobman


def _tiago_meshes() -> list[Path]:
    import example_robot_data

    root = Path(example_robot_data.getModelPath("tiago_description/robots/tiago.urdf")) / "tiago_description"
    return sorted(p for p in root.rglob("*") if p.suffix.lower() == ".stl")


def test_tiagos_stl_meshes_give_trimeshs_vertices():
    meshes = _tiago_meshes()
    assert len(meshes) >= 20, meshes  # the wheels', casters' and base's among them
    for path in meshes:
        expected = np.asarray(trimesh.load(str(path), force="mesh").vertices, dtype=float)
        np.testing.assert_array_equal(merged_vertices(stl_vertices(path)), expected, err_msg=str(path))


def test_tiagos_torques_no_longer_import_trimesh(tmp_path):
    """The contact analysis measured TIAGo's caster meshes through trimesh (0.3-0.7 CPU s of import before the
    figures could start); the STL reader gives the same contacts without it."""
    import subprocess
    import sys

    code = ("import sys, warnings; warnings.simplefilter('ignore'); from mobman.files.scenario import load_scenario;"
            "from mobman.dynamics.inverse import torques;"
            "s = load_scenario('examples/tiago_arc.toml'); v = s.verdict(torques(s.robot, s.motion()));"
            "print('trimesh' in sys.modules, v.contact is not None)")  # fmt: skip
    root = Path(__file__).resolve().parents[2]
    done = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False True", done.stdout  # no trimesh, and the contact analysed
