"""Result files: one writer and one reader for the CSV column contract.

Columns (other tools read these; more columns may follow them):
``t``; for each of x_F, y_F, phi, theta_1, theta_2 the value, ``_dot`` and
``_ddot``; ``theta_1_dddot``, ``theta_2_dddot``; ``theta_l_dot``,
``theta_r_dot``; ``tau_l``, ``tau_r``, ``tau_1``, ``tau_2`` [N m];
``lambda`` [N]; ``residual`` [m/s]; ``x_E``, ``y_E`` [m]. Extra columns:
``theta_l``, ``theta_r`` (wheel angles [rad], integrated from the rates by
the trapezoidal rule, for the viewer), ``theta_l_ddot``, ``theta_r_ddot``
and ``fit_residual``.

Files are written whole or not at all: to a temporary file beside the
target, then renamed.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mobman.dynamics import TorqueResult
from mobman.errors import MobmanError, OutputError

COORDINATES = ("x_F", "y_F", "phi")


def coordinate_names(n_arm: int, joints: tuple[str, ...] | None = None) -> tuple[str, ...]:
    """x_F, y_F, phi, then theta_1, ..., theta_n (the paper's names) or the URDF's joint names."""
    arm = joints if joints is not None else tuple(f"theta_{i + 1}" for i in range(n_arm))
    return (*COORDINATES, *arm)


def result_columns(result: TorqueResult, joints: tuple[str, ...] | None = None) -> dict[str, NDArray[np.float64]]:
    """The result as named columns, in file order.

    ``joints``: the arm coordinates' names; None gives the paper's theta_i and tau_i (the contract of
    ``mobman paper``), a robot's joint names give ``<joint>``, ``<joint>_dot``... and ``tau_<joint>``.
    """
    m = result.motion
    n_arm = m.joint_jerk.shape[1]
    names = coordinate_names(n_arm, joints)
    arm = names[3:]
    torques = [f"tau_{k + 1}" for k in range(n_arm)] if joints is None else [f"tau_{j}" for j in joints]
    cols: dict[str, NDArray[np.float64]] = {"t": m.t}
    for i, name in enumerate(names):
        cols[name] = m.q[:, i]
        cols[f"{name}_dot"] = m.q_dot[:, i]
        cols[f"{name}_ddot"] = m.q_ddot[:, i]
    for i, name in enumerate(arm):
        cols[f"{name}_dddot"] = m.joint_jerk[:, i]
    cols["theta_l_dot"], cols["theta_r_dot"] = result.wheel_rate.T
    for i, name in enumerate(("tau_l", "tau_r", *torques)):
        cols[name] = result.tau[:, i]
    cols["lambda"] = result.lam
    cols["residual"] = result.residual
    cols["x_E"], cols["y_E"] = result.end_effector.T
    cols["theta_l"], cols["theta_r"] = result.wheel_angle.T
    cols["theta_l_ddot"], cols["theta_r_ddot"] = result.wheel_acc.T
    cols["fit_residual"] = result.fit_residual
    return cols


def csv_text(columns: Mapping[str, NDArray[np.float64]]) -> str:
    """CSV text of equal-length columns, each value in its shortest exact (round-trip) form."""
    names = list(columns)
    table = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    lines = [",".join(names)]
    lines.extend(",".join(map(repr, row)) for row in table.tolist())
    return "\n".join(lines) + "\n"


def write_files(files: Mapping[Path, str | bytes]) -> None:
    """Write every file whole, or none: each goes to a temporary file, then all are renamed.

    Raises :class:`OutputError` naming the path that could not be written.
    """
    staged: list[tuple[str, Path]] = []
    umask = os.umask(0)
    os.umask(umask)
    try:
        for path, content in files.items():
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
            except OSError as exc:
                raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from exc
            staged.append((tmp, path))
            os.chmod(tmp, 0o666 & ~umask)  # as open() would create it, not mkstemp's 0600
            with os.fdopen(fd, "wb") as fh:
                fh.write(content.encode("utf-8") if isinstance(content, str) else content)
        for tmp, path in staged:
            os.replace(tmp, path)
        staged = []
    finally:
        for tmp, _ in staged:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass


def read_csv(path: Path, required: tuple[str, ...] = ("t",)) -> dict[str, NDArray[np.float64]]:
    """Read a result file into named columns; errors name the file and the problem."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise MobmanError(f"cannot read {path}: {exc.strerror or exc}") from exc
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise MobmanError(f"{path} is empty")
    header, body = rows[0], rows[1:]
    missing = [c for c in required if c not in header]
    if missing:
        raise MobmanError(f"{path} lacks the column(s) {', '.join(missing)}")
    try:
        table = np.array([[float(x) for x in row] for row in body if row], dtype=float)
    except ValueError as exc:
        raise MobmanError(f"{path}: {exc}") from exc
    if table.ndim != 2 or table.shape[1] != len(header):
        raise MobmanError(f"{path}: every row must have {len(header)} values")
    return {name: table[:, i] for i, name in enumerate(header)}
