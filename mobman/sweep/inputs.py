"""The files a sweep's scenarios read, by content: part of every case key, so a resume never reuses a row
computed from another robot or other samples.

A scenario names files by path (relative to its folder): its robot's URDF (``robot = "my_robot.urdf"``), a
``csv`` joint's ``file``, a recorded run's ``bag``, a ROS file's ``file``. A case key made of the scenario's
tables alone would stay the same when such a file changes between an interrupted run and its ``--resume``,
which would then keep the old rows beside new ones; the SHA-256 of each file's bytes goes into the key
instead. The meshes a URDF names are not read here: replacing a mesh under the same name is not seen.
"""

from __future__ import annotations

import hashlib
import os
import stat
from collections.abc import Iterator
from pathlib import Path
from typing import Any

FILE_KEYS = ("file", "bag")
"""Scenario keys, in any table, whose string value is a file's path."""
BLOCK = 1 << 20
"""[bytes] read at a time while hashing a file."""


def named_files(value: Any, top: bool = True) -> Iterator[str]:
    """The file paths a scenario table (or a varied value of one: ``top`` False) names, as written."""
    if isinstance(value, dict):
        for key, item in value.items():
            if isinstance(item, str) and (key in FILE_KEYS or (top and key == "robot" and item.endswith(".urdf"))):
                yield item
            else:
                yield from named_files(item, top=False)
    elif isinstance(value, list):
        for item in value:
            yield from named_files(item, top=False)


def value_files(path: str, value: Any) -> list[str]:
    """The file paths a varied value names: the value itself for ``robot`` (a URDF) or a ``file``/``bag`` key, or
    those inside a table or list."""
    last = path.rsplit(".", 1)[-1]
    if isinstance(value, str):
        named = (path == "robot" and value.endswith(".urdf")) or last in FILE_KEYS
        return [value] if named else []
    return list(named_files(value, top=False))


def file_digest(folder: Path, name: str) -> str:
    """SHA-256 of the bytes of file ``name`` (relative to ``folder``); a file that cannot be read, or is not a
    regular file (never opened: a FIFO would block), gets a marker (the case's validation says why)."""
    digest = hashlib.sha256()
    try:
        path = folder / name
        if not stat.S_ISREG(os.stat(path).st_mode):  # a FIFO or a device would block or never end
            return f"not a regular file {name}"
        with open(path, "rb") as handle:
            while block := handle.read(BLOCK):
                digest.update(block)
    except (OSError, ValueError):
        return f"unreadable {name}"
    return digest.hexdigest()


def contents(names: list[str], folder: Path, known: dict[str, str] | None = None) -> list[str]:
    """The digest of each named file; ``known`` keeps those already read (a sweep reads each file once)."""
    known = {} if known is None else known
    for name in names:
        if name not in known:
            known[name] = file_digest(folder, name)
    return [known[name] for name in names]
