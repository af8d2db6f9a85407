"""A meshcat scene recorded in memory and written as one self-contained HTML page, with no server.

meshcat-python sends each drawing command (set_object, set_transform,
set_property, set_animation: a dict packed with msgpack) to a server
process, which keeps the latest per scene path and, asked for a static
page, writes them after the viewer's JavaScript bundle. :class:`Recorder`
offers the same path API as ``meshcat.Visualizer`` (``rec["robot"]["link"]
.set_object(...)``, ``set_transform``, ``set_property``, ``set_animation``;
``meshcat.animation.Animation.at_frame(rec, k)`` works on it), keeps the
packed commands itself and writes the page: three.js and the viewer are
inlined from the meshcat package, so the file opens from disk with no
network, and recording starts no process and opens no socket.
"""

from __future__ import annotations

import base64
import html
import uuid
from functools import cache
from pathlib import Path as FilePath
from typing import Any

import meshcat
import meshcat.geometry as mg
import msgpack
import numpy as np
import umsgpack
from meshcat.commands import SetAnimation, SetObject, SetProperty, SetTransform
from meshcat.path import Path
from numpy.typing import ArrayLike, NDArray

from mobman.errors import ViewerError

VIEWER_BUNDLE = FilePath(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"

_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{bundle}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
for (const packed of {commands}) {{
  const text = atob(packed);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}}
{script}
</script>
</body>
</html>
"""


@cache
def _bundle() -> str:
    try:
        text = VIEWER_BUNDLE.read_text(encoding="utf-8")
    except OSError as exc:
        raise ViewerError(f"cannot read meshcat's viewer bundle {VIEWER_BUNDLE}: {exc.strerror or exc}") from exc
    if "</script" in text.lower():  # it could not be inlined in a <script> element
        raise ViewerError(f"meshcat's viewer bundle {VIEWER_BUNDLE} cannot be inlined: it contains '</script'")
    return text


def _extension(value: Any) -> msgpack.ExtType:
    if isinstance(value, umsgpack.Ext):  # meshcat's numpy arrays (vertices, faces)
        return msgpack.ExtType(value.type, value.data)
    raise TypeError(f"cannot pack {type(value).__name__} into a meshcat command")


def pack(command: dict[str, Any]) -> bytes:
    """The msgpack bytes of a lowered meshcat command, as meshcat-python packs what it sends (umsgpack).

    Packed by msgpack's C extension: the same bytes (floats as doubles, the shortest integer and string
    forms, meshcat's arrays as extension types), at the speed an animation of thousands of keyframes needs.
    """
    return msgpack.packb(command, default=_extension)


class _Node:
    __slots__ = ("object", "properties", "transform")

    def __init__(self) -> None:
        self.object: bytes | None = None
        self.properties: list[bytes] = []
        self.transform: bytes | None = None


class _Commands:
    """The latest commands per scene path, kept as meshcat's server keeps them."""

    def __init__(self) -> None:
        self.nodes: dict[str, _Node] = {}
        self.animation: bytes | None = None
        self.uuids: dict[str, str] = {}

    def add(self, lowered: dict[str, Any]) -> None:
        kind = lowered["type"]
        packed = pack(self.numbered(lowered) if kind == "set_object" else lowered)  # only objects carry uuids
        if kind == "set_animation":
            self.animation = packed
            return
        node = self.nodes.setdefault(lowered["path"], _Node())
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            node.transform = packed
        else:
            node.properties.append(packed)

    def numbered(self, lowered: dict[str, Any]) -> Any:
        """``lowered`` with meshcat's random uuids (uuid1: time and host) replaced by numbered ones, in the
        order they are first defined, so that the same scene gives the same page."""

        def defined(value: Any) -> None:
            if isinstance(value, dict):
                for key, item in value.items():
                    if key == "uuid" and isinstance(item, str) and item not in self.uuids:
                        self.uuids[item] = str(uuid.UUID(int=len(self.uuids) + 1))
                    defined(item)
            elif isinstance(value, list):
                for item in value:
                    defined(item)

        def renamed(value: Any) -> Any:
            if isinstance(value, dict):
                return {key: renamed(item) for key, item in value.items()}
            if isinstance(value, list):
                return [renamed(item) for item in value]
            return self.uuids.get(value, value) if isinstance(value, str) else value

        defined(lowered)
        return renamed(lowered)

    def ordered(self) -> list[bytes]:
        out: list[bytes] = []
        for node in self.nodes.values():
            out += [c for c in (node.object, *node.properties, node.transform) if c is not None]
        if self.animation is not None:
            out.append(self.animation)
        return out


class Recorder:
    """meshcat.Visualizer's path API, recording the commands instead of sending them to a server.

    ``Recorder()`` is the scene root (path ``/meshcat``, as meshcat's);
    indexing returns the recorder of a sub-path sharing the same commands
    (a name starting with "/" is absolute, for example ``"/Cameras/default"``).
    """

    __slots__ = ("_commands", "path")

    def __init__(self) -> None:
        self._commands = _Commands()
        self.path = Path(("meshcat",))

    def __getitem__(self, name: str) -> Recorder:
        child = Recorder.__new__(Recorder)
        child._commands, child.path = self._commands, self.path.append(name)
        return child

    def set_object(self, geometry: Any, material: Any = None) -> None:
        """A meshcat geometry with a material, or an object (``mg.Object`` subclass), at this path."""
        self._commands.add(SetObject(geometry, material, self.path).lower())

    def set_transform(self, matrix: ArrayLike) -> None:
        """This path's placement in its parent's frame: a 4x4 homogeneous matrix [m]."""
        self._commands.add(SetTransform(np.asarray(matrix, dtype=float), self.path).lower())

    def set_property(self, key: str, value: Any) -> None:
        """A three.js property of the object at this path (``"position"``, ``"visible"``, ...)."""
        self._commands.add(SetProperty(key, value, self.path).lower())

    def set_animation(self, animation: Keyframes, play: bool = True, repetitions: int = 1) -> None:
        """The scene's animation (one per scene: a new one replaces it)."""
        self._commands.add(SetAnimation(animation, play=play, repetitions=repetitions).lower())

    def static_html(self, title: str = "mobman", script: str = "") -> str:
        """The self-contained page replaying the recorded commands; ``script`` is JavaScript run after them."""
        # base64 needs no escaping in a JSON string: the list written as json.dumps writes it, without its scan
        commands = "[" + ", ".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in self._commands.ordered()) + "]"
        return _PAGE.format(title=html.escape(title), bundle=_bundle(), commands=commands, script=script)


class MeshFile(mg.Object):
    """A mesh file drawn with the materials it carries (meshcat's ``_meshfile_object``).

    three.js's loaders read the file in the page: a COLLADA file's effects,
    an OBJ file's MTL library (``mtl``). ``resources`` maps a file name the
    mesh refers to (a texture image) to its content as a ``data:`` URI.
    """

    def __init__(self, mesh_format: str, data: str, mtl: str | None = None, resources: dict[str, str] | None = None):
        mg.SceneElement.__init__(self)
        self.mesh_format, self.data, self.mtl = mesh_format, data, mtl
        self.resources = dict(resources or {})

    def lower(self) -> dict[str, Any]:
        obj: dict[str, Any] = {
            "uuid": self.uuid,
            "type": "_meshfile_object",
            "format": self.mesh_format,
            "data": self.data,
            "resources": self.resources,
            "matrix": np.eye(4).flatten().tolist(),
        }
        if self.mtl is not None:
            obj["mtl_library"] = self.mtl
        return {"metadata": {"version": 4.5, "type": "Object"}, "geometries": [], "materials": [], "object": obj}


class Keyframes:
    """A meshcat animation built from arrays: per scene path, tracks keyed at every frame 0, 1, ...

    ``set_animation`` lowers it to the command meshcat's ``Animation`` lowers to after
    ``at_frame(rec, k).set_transform(...)`` at every frame: for each path in the order first
    keyed, its tracks in the order first set, a transform giving a position and a quaternion
    track. The quaternions are meshcat's (``transformations.quaternion_from_matrix``: the
    eigenvector of the largest eigenvalue of its symmetric matrix K), computed for all frames at once.
    """

    def __init__(self, fps: int) -> None:
        self.fps = fps
        self.clips: dict[str, list[tuple[str, str, list[Any]]]] = {}

    def track(self, node: Recorder, prop: str, jstype: str, values: Any) -> None:
        """``values[k]``: the three.js property ``prop`` (of type ``jstype``) of ``node`` at frame k."""
        rows = values.tolist() if isinstance(values, np.ndarray) else [list(v) for v in values]
        self.clips.setdefault(node.path.lower(), []).append((prop, jstype, rows))

    def transforms(self, node: Recorder, matrices: NDArray[np.float64]) -> None:
        """``matrices[k]``: the 4x4 placement of ``node`` in its parent's frame at frame k [m]."""
        matrices = np.asarray(matrices, dtype=float)
        self.track(node, "position", "vector3", matrices[:, :3, 3])
        self.track(node, "quaternion", "quaternion", quaternions(matrices))

    def lower(self) -> list[dict[str, Any]]:
        return [
            {"path": path, "clip": {"fps": self.fps, "name": "default", "tracks": [
                {"name": "." + prop, "type": jstype, "keys": [{"time": k, "value": v} for k, v in enumerate(values)]}
                for prop, jstype, values in tracks
            ]}}
            for path, tracks in self.clips.items()
        ]  # fmt: skip


def quaternions(matrices: NDArray[np.float64]) -> NDArray[np.float64]:
    """three.js quaternions (x, y, z, w), w >= 0, of the rotations of ``matrices`` (n, 4, 4), as meshcat's.

    meshcat's ``quaternion_from_matrix`` (not ``isprecise``) element for element: the symmetric
    matrix K of the rotation (lower triangle), its eigenvector of the largest eigenvalue, w made
    non-negative; the stacked ``eigh`` solves each matrix as a single call does, bit for bit.
    """
    m = matrices[:, :3, :3]
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = (m[:, i, j] for i in range(3) for j in range(3))
    k = np.zeros((len(m), 4, 4))
    k[:, 0, 0] = m00 - m11 - m22
    k[:, 1, 0], k[:, 1, 1] = m01 + m10, m11 - m00 - m22
    k[:, 2, 0], k[:, 2, 1], k[:, 2, 2] = m02 + m20, m12 + m21, m22 - m00 - m11
    k[:, 3, 0], k[:, 3, 1], k[:, 3, 2], k[:, 3, 3] = m21 - m12, m02 - m20, m10 - m01, m00 + m11 + m22
    k /= 3.0
    w, v = np.linalg.eigh(k)
    q = v[np.arange(len(m)), :, np.argmax(w, axis=1)]  # (x, y, z, w) by K's row order
    return np.where(q[:, 3:] < 0.0, -q, q)
