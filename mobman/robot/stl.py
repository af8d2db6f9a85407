"""STL files read with numpy: binary or ASCII, their vertices as trimesh gives them, without importing trimesh.

Importing trimesh costs 0.3-0.7 CPU s (benchmarks/end_to_end.py), paid by every command that measures a mesh
(a wheel's radius, a caster's contact) before it can start drawing. trimesh merges an STL's repeated vertices
(each triangle lists its own three) by their coordinates rounded to 8 decimals, keeping each first
occurrence in file order: :func:`merged_vertices` does the same (equal to trimesh's arrays, element for
element, on TIAGo's 27 STL meshes: tests/robot/test_stl.py).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

_HEADER = 80  # bytes before a binary STL's triangle count
_RECORD = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
_VERTEX = re.compile(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)")
MERGE_DIGITS = 8
"""Decimals of the coordinates by which repeated vertices are merged (trimesh's tol.merge = 1e-8)."""


def stl_vertices(path: Path) -> NDArray[np.float64] | None:
    """The vertices (n, 3) of a binary or ASCII STL file [file units], or None when it does not read as one."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if len(data) >= _HEADER + 4:
        count = int(np.frombuffer(data, "<u4", 1, _HEADER)[0])
        if count > 0 and len(data) == _HEADER + 4 + count * _RECORD.itemsize:
            records = np.frombuffer(data, _RECORD, count, _HEADER + 4)
            vertices = records["vertices"].reshape(-1, 3).astype(float)
            return vertices if np.all(np.isfinite(vertices)) else None
    if data.lstrip()[:5].lower() != b"solid":
        return None
    try:
        vertices = np.array(_VERTEX.findall(data), dtype=float)
    except ValueError:
        return None
    if vertices.ndim != 2 or len(vertices) < 3 or not np.all(np.isfinite(vertices)):
        return None
    return vertices



def merged_vertices(vertices: NDArray[np.float64]) -> NDArray[np.float64]:
    """``vertices`` (n, 3) without repeats: those equal when rounded to :data:`MERGE_DIGITS` decimals count once,
    as first met, in their order."""
    _, first = np.unique(np.round(vertices, MERGE_DIGITS), axis=0, return_index=True)
    return vertices[np.sort(first)]
