"""The animation's keyframes built from arrays are meshcat's own: the same quaternions, bit for bit, and the
same packed command as meshcat's Animation packed by meshcat's umsgpack."""

from __future__ import annotations

import meshcat.transformations as mt
import numpy as np
import pinocchio as pin
import umsgpack
from meshcat.animation import Animation
from meshcat.commands import SetAnimation

from mobman.report.scene import Keyframes, Recorder, pack, quaternions

FRAMES = 50


def _placements(rng: np.random.Generator, n: int) -> np.ndarray:
    out = np.empty((n, 4, 4))
    for k in range(n):
        out[k] = pin.SE3.Random().homogeneous
    out[: n // 5, :3, :3] = np.eye(3)  # identity rotations: meshcat's w = 1 case
    out[n // 5 : n // 4, :3, :3] = np.diag([1.0, -1.0, -1.0])  # half turns: w = 0
    out[:, :3, 3] = rng.uniform(-2.0, 2.0, (n, 3))
    return out


def test_quaternions_are_meshcats_bit_for_bit():
    pin.seed(0)
    matrices = _placements(np.random.default_rng(0), 400)
    expected = np.array([(lambda q: [q[1], q[2], q[3], q[0]])(mt.quaternion_from_matrix(m)) for m in matrices])
    assert np.array_equal(quaternions(matrices), expected)  # bitwise (array_equal of floats, no tolerance)
    assert np.all(quaternions(matrices)[:, 3] >= 0.0)


def test_keyframes_pack_as_meshcats_animation():
    pin.seed(1)
    rng = np.random.default_rng(1)
    robot, marker = _placements(rng, FRAMES), _placements(rng, FRAMES)
    scale = rng.uniform(0.1, 2.0, FRAMES)
    rec = Recorder()
    reference = Animation(default_framerate=30)
    for k in range(FRAMES):
        with reference.at_frame(rec, k) as frame:
            frame["robot"]["link_0"].set_transform(robot[k])
            frame["overlays"]["zmp"].set_transform(marker[k])
            frame["overlays"]["zmp"].set_property("scale", "vector3", [1.0, float(scale[k]), 1.0])
    keys = Keyframes(30)
    keys.transforms(rec["robot"]["link_0"], robot)
    keys.transforms(rec["overlays"]["zmp"], marker)
    keys.track(rec["overlays"]["zmp"], "scale", "vector3", [[1.0, float(s), 1.0] for s in scale])
    ours = pack(SetAnimation(keys, play=True, repetitions=1000).lower())
    theirs = umsgpack.packb(SetAnimation(reference, play=True, repetitions=1000).lower())
    assert ours == theirs


def test_objects_with_arrays_pack_as_umsgpack_packs_them():
    import meshcat.geometry as mg
    from meshcat.commands import SetObject
    from meshcat.path import Path

    rng = np.random.default_rng(2)
    for n in (1, 2, 5, 300, 30_000):  # every msgpack extension size class: fixext, ext8, ext16, ext32
        points = mg.PointsGeometry(rng.uniform(-1, 1, (3, n)).astype(np.float32))
        command = SetObject(mg.Line(points, mg.LineBasicMaterial(color=0xFF0000)), None, Path(("meshcat", "a"))).lower()
        assert pack(command) == umsgpack.packb(command), n
