"""Result files: one definition of their columns, a JSON sidecar naming the robot, one reader.

Columns (other tools read these; more columns may follow them), for a robot
whose arm coordinates are named c_1, ..., c_n (the paper's robot:
``theta_1``, ``theta_2``; any other robot: its URDF joint names):

- ``t`` [s];
- ``x_F``, ``y_F``, ``phi``, c_1, ..., c_n, each with ``_dot`` and ``_ddot``
  (exact derivatives); ``c_i_dddot`` (joint jerks);
- ``theta_l_dot``, ``theta_r_dot`` (wheel rates, Eq. (2)) [rad/s];
- ``tau_l``, ``tau_r`` [N m] and one effort per arm joint (the paper:
  ``tau_1``, ``tau_2``; otherwise ``tau_<joint>``) [N m, or N for a
  prismatic joint];
- ``lambda`` [N], ``residual`` [m/s], ``x_E``, ``y_E`` [m];
- extra: ``z_E`` [m], ``theta_l``, ``theta_r`` (wheel angles, trapezoidal
  integral of the rates) [rad], ``theta_l_ddot``, ``theta_r_ddot``
  [rad/s^2], ``fit_residual``.

Units follow each joint's type: revolute rad, rad/s, N m; prismatic m, m/s,
N. Beside every ``NAME.csv`` mobman writes ``NAME.json`` (the sidecar): the
robot's source (the paper's tables with their parameters, an
example-robot-data name, or a URDF path with its SHA-256), the wheel joints,
the reference point, the end effector, every column's unit and joint, and
mobman's version. :func:`read_result` loads the robot back from it, so any
result file can be viewed or replayed.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mobman.errors import MobmanError, ResultFileError, RobotError, shown

FORMAT = "mobman-result"
FORMAT_VERSION = 1
COORDINATES = ("x_F", "y_F", "phi")
WHEEL_COLUMNS = ("theta_l", "theta_r")
MAX_CSV_BYTES = 2 * 1024**3
"""Result files larger than this [bytes] are refused before they are read."""
MAX_SIDECAR_BYTES = 16 * 1024**2
"""Sidecars larger than this [bytes] are refused before they are read."""
MAX_MAGNITUDE = 1e9
"""Numbers beyond this magnitude (in SI units) cannot describe a robot's motion: refused in scenario files and,
for times, coordinates and their rates, in result files (1e308 m of x_F, 1e200 rad of heading)."""

_PRISMATIC = ("PX", "PY", "PZ", "PrismaticUnaligned", "Prismatic")


def joint_kind(model: Any, name: str) -> str:
    """'prismatic' or 'revolute' for a 1-DoF joint of a Pinocchio model."""
    label = model.joints[model.getJointId(name)].shortname().replace("JointModel", "")
    return "prismatic" if label.startswith(_PRISMATIC) else "revolute"


UNITS = {
    "revolute": ("rad", "rad/s", "rad/s^2", "rad/s^3", "N m"),
    "prismatic": ("m", "m/s", "m/s^2", "m/s^3", "N"),
}
"""Units by joint type: position, velocity, acceleration, jerk, effort."""


@dataclass(frozen=True)
class Layout:
    """The columns of a robot's result file, with their units and joints.

    Attributes:
        arm: column stem of each arm coordinate (``theta_1``... or URDF joint names).
        joints: the URDF joint of each arm coordinate.
        kinds: "revolute" or "prismatic" per arm joint.
        efforts: effort column of each actuator: ``tau_l``, ``tau_r``, then one per arm joint.
        wheels: the URDF joints of the left and right wheel.
    """

    arm: tuple[str, ...]
    joints: tuple[str, ...]
    kinds: tuple[str, ...]
    efforts: tuple[str, ...]
    wheels: tuple[str, str]

    @property
    def coordinates(self) -> tuple[str, ...]:
        """x_F, y_F, phi, then the arm coordinates."""
        return (*COORDINATES, *self.arm)

    @property
    def rates(self) -> tuple[str, ...]:
        """The actuated rates in actuator order: wheel rates, then arm joint rates."""
        return ("theta_l_dot", "theta_r_dot", *(f"{a}_dot" for a in self.arm))

    def units(self) -> dict[str, str]:
        """Unit of every column this layout defines."""
        out = {"t": "s"}
        kinds = ("prismatic", "prismatic", "revolute", *self.kinds)
        for name, kind in zip(self.coordinates, kinds):
            pos, vel, acc, jerk, _ = UNITS[kind]
            out.update({name: pos, f"{name}_dot": vel, f"{name}_ddot": acc})
            if name in self.arm:
                out[f"{name}_dddot"] = jerk
        out.update({"theta_l_dot": "rad/s", "theta_r_dot": "rad/s"})
        for name, kind in zip(self.efforts, ("revolute", "revolute", *self.kinds)):
            out[name] = UNITS[kind][4]
        out.update({"lambda": "N", "residual": "m/s", "x_E": "m", "y_E": "m", "z_E": "m"})
        out.update({"theta_l": "rad", "theta_r": "rad", "theta_l_ddot": "rad/s^2", "theta_r_ddot": "rad/s^2"})
        out["fit_residual"] = "N, N m"
        return out

    def column_joints(self) -> dict[str, str]:
        """The URDF joint behind each joint-specific column."""
        out = {}
        for stem, joint, effort in zip(self.arm, self.joints, self.efforts[2:]):
            out.update({stem: joint, f"{stem}_dot": joint, f"{stem}_ddot": joint, f"{stem}_dddot": joint})
            out[effort] = joint
        for side, joint, effort in zip("lr", self.wheels, self.efforts[:2]):
            out.update({f"theta_{side}": joint, f"theta_{side}_dot": joint, f"theta_{side}_ddot": joint})
            out[effort] = joint
        return out


def layout(robot: Any) -> Layout:
    """The result-file layout of ``robot``: the paper's names for the paper's robot, URDF names otherwise."""
    joints = tuple(robot.arm_joints)
    kinds = tuple(joint_kind(robot.model, j) for j in joints)
    wheels = (robot.wheels[0].joint, robot.wheels[1].joint)
    if robot.params is not None:
        arm = tuple(f"theta_{i + 1}" for i in range(len(joints)))
        efforts = ("tau_l", "tau_r", *(f"tau_{i + 1}" for i in range(len(joints))))
    else:
        arm = joints
        efforts = ("tau_l", "tau_r", *(f"tau_{j}" for j in joints))
    return Layout(arm, joints, kinds, efforts, wheels)


def result_columns(result: Any, columns: Layout) -> dict[str, NDArray[np.float64]]:
    """A :class:`mobman.dynamics.inverse.TorqueResult` as named columns, in file order."""
    m = result.motion
    cols: dict[str, NDArray[np.float64]] = {"t": m.t}
    for i, name in enumerate(columns.coordinates):
        cols[name] = m.q[:, i]
        cols[f"{name}_dot"] = m.q_dot[:, i]
        cols[f"{name}_ddot"] = m.q_ddot[:, i]
    for i, name in enumerate(columns.arm):
        cols[f"{name}_dddot"] = m.joint_jerk[:, i]
    cols["theta_l_dot"], cols["theta_r_dot"] = result.wheel_rate.T
    for i, name in enumerate(columns.efforts):
        cols[name] = result.tau[:, i]
    cols["lambda"] = result.lam
    cols["residual"] = result.residual
    cols["x_E"], cols["y_E"], cols["z_E"] = result.end_effector.T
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


def urdf_sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def robot_record(robot: Any) -> dict[str, Any]:
    """How to load ``robot`` again: what the sidecar's "robot" entry holds."""
    record: dict[str, Any] = {"name": robot.name, "loaded_as": robot.loaded_as}
    if robot.params is not None:
        record["kind"] = "paper"
        record["params"] = dataclasses.asdict(robot.params)
    elif robot.loaded_as in _example_names():
        record["kind"] = "example-robot-data"
    else:
        record["kind"] = "urdf"
        record["path"] = str(Path(robot.source).resolve())
    record["options"] = {k: list(v) if isinstance(v, tuple) else v for k, v in robot.options}
    record["payloads"] = [dict(p) for p in robot.payloads]
    record["urdf_sha256"] = urdf_sha256(robot.urdf)
    record["wheels"] = [w.joint for w in robot.wheels]
    record["wheel_radius"] = robot.wheels[0].radius
    record["track"] = robot.track
    record["reference_offset"] = robot.reference_offset
    record["end_effector"] = robot.end_effector
    return record


def _example_names() -> tuple[str, ...]:
    from mobman.robot.robot import EXAMPLE_ROBOTS

    return EXAMPLE_ROBOTS


def sidecar(robot: Any, columns: Layout, names: list[str], extra_units: Mapping[str, str] | None = None) -> str:
    """The JSON sidecar of a result file with columns ``names`` (in file order)."""
    from mobman.version import __version__

    units = {**columns.units(), **(extra_units or {})}
    joints = columns.column_joints()
    described = {}
    for name in names:
        entry = {"unit": units.get(name, "")}
        if name in joints:
            entry["joint"] = joints[name]
        described[name] = entry
    doc = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "mobman_version": __version__,
        "robot": robot_record(robot),
        "arm": {"columns": list(columns.arm), "joints": list(columns.joints), "kinds": list(columns.kinds)},
        "efforts": list(columns.efforts),
        "columns": described,
    }
    return json.dumps(doc, indent=1) + "\n"


def sidecar_path(csv_path: Path) -> Path:
    return Path(csv_path).with_suffix(".json")


def result_files(
    stem: str, robot: Any, columns: Mapping[str, NDArray[np.float64]], extra_units: Mapping[str, str] | None = None
) -> dict[str, str]:
    """``{stem}.csv`` and its sidecar ``{stem}.json``."""
    return {
        f"{stem}.csv": csv_text(columns),
        f"{stem}.json": sidecar(robot, layout(robot), list(columns), extra_units),
    }


def read_csv(path: Path, required: tuple[str, ...] = ("t",), max_bytes: int = MAX_CSV_BYTES) -> dict[str, NDArray]:
    """Read a CSV of numbers with a header row into named columns; errors name the file and the problem."""
    path = Path(path)
    if "\0" in str(path):
        raise ResultFileError(f"cannot read {shown(str(path))}: the path contains a NUL byte")
    try:
        regular = path.is_file()
        what = (
            ""
            if regular
            else "is a directory"
            if path.is_dir()
            else "does not exist"
            if not path.exists()
            else "is not a file"
        )
        size = path.stat().st_size if regular else 0
    except OSError as exc:
        raise ResultFileError(f"cannot read {path}: {exc.strerror or exc}") from exc
    if not regular:
        raise ResultFileError(f"cannot read {path}: it {what}")
    if size > max_bytes:
        raise ResultFileError(f"{path} has {size} bytes, more than the limit of {max_bytes} bytes")
    try:
        with open(path, encoding="utf-8-sig", newline="") as fh:
            header_line = fh.readline()
            header = [h.strip() for h in header_line.rstrip("\r\n").split(",")]
            if not header_line.strip():
                raise ResultFileError(f"{path} is empty")
            bad = [h for h in header if not h]
            if bad:
                raise ResultFileError(f"{path}: the header row has an empty column name")
            missing = [c for c in required if c not in header]
            if missing:
                raise ResultFileError(f"{path} lacks the column(s) {names_list(missing)}")
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # "input contained no data": the empty table is reported below
                    table = np.loadtxt(fh, delimiter=",", dtype=float, ndmin=2)
            except ValueError as exc:
                text = _first_line(exc)
                changed = re.search(r"number of columns changed from (\d+) to (\d+) at row (\d+)", text)
                if changed:
                    old, new, row = changed.groups()
                    text = f"row {row} has {new} values where the rows before have {old}"
                raise ResultFileError(f"{path}: {text}") from exc
    except UnicodeDecodeError as exc:
        raise ResultFileError(f"{path} is not a text CSV file (byte {exc.start} is not UTF-8)") from exc
    except OSError as exc:
        raise ResultFileError(f"cannot read {path}: {exc.strerror or exc}") from exc
    if table.shape[0] == 0:
        raise ResultFileError(f"{path} has a header but no rows of values")
    if table.shape[1] != len(header):
        raise ResultFileError(f"{path}: rows have {table.shape[1]} values, the header names {len(header)} columns")
    return {name: table[:, i] for i, name in enumerate(header)}


def names_list(names: Sequence[str], most: int = 8) -> str:
    """``a, b, c`` for a few names; the first ``most`` and how many more for a long list."""
    names = list(names)
    if len(names) <= most:
        return ", ".join(names)
    return f"{', '.join(names[:most])} and {len(names) - most} more"


def _first_line(exc: BaseException) -> str:
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return text if len(text) <= 200 else text[:200] + "..."


@dataclass(frozen=True)
class ResultFile:
    """A result file read back: its robot, its layout and its columns."""

    path: Path
    robot: Any
    layout: Layout
    columns: dict[str, NDArray[np.float64]]


def read_sidecar(csv_path: Path) -> dict[str, Any] | None:
    """The sidecar of ``csv_path`` as a dict, None when there is none."""
    side = sidecar_path(csv_path)
    if not side.is_file():
        return None
    try:
        if side.stat().st_size > MAX_SIDECAR_BYTES:
            raise ResultFileError(f"the sidecar {side} has more than {MAX_SIDECAR_BYTES} bytes, the limit")
        doc = json.loads(side.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:  # ValueError: bad JSON, not UTF-8, a number too long to convert
        raise ResultFileError(f"cannot read the sidecar {side}: {_first_line(exc)}") from exc
    except RecursionError:
        raise ResultFileError(f"cannot read the sidecar {side}: its arrays or objects are nested too deeply") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or not isinstance(doc.get("robot"), dict):
        raise ResultFileError(f'{side} is not a mobman result sidecar (no "format": "{FORMAT}")')
    version = doc.get("format_version")
    if type(version) is not int or version != FORMAT_VERSION:
        raise ResultFileError(
            f"{side} has format_version {shown(version)}; this mobman reads format_version {FORMAT_VERSION}"
        )
    return doc


def robot_from_record(
    record: dict[str, Any], where: str, source: str | None = None, overrides: dict[str, Any] | None = None
) -> Any:
    """Load the robot a sidecar names; a moved or changed URDF is an error naming both hashes.

    ``source`` (a name or URDF path) replaces the sidecar's robot but keeps its load options and payloads;
    ``overrides`` replace some of those options. Either one skips the hash check (the robot is asked for).
    """
    from mobman.robot.paper_parameters import PaperParameters
    from mobman.robot.robot import load_robot

    kind = record.get("kind")
    options = record.get("options", {})
    if not isinstance(options, dict):
        raise ResultFileError(f"{where}: the robot's options must be a table, got {options!r}")
    options = {k: tuple(v) if isinstance(v, list) else v for k, v in options.items()}
    options.update(overrides or {})
    try:
        if source is not None:
            robot = load_robot(source, **options)
        elif kind == "paper":
            robot = load_robot(params=PaperParameters(**record.get("params", {})), **options)
        elif kind == "example-robot-data":
            robot = load_robot(str(record.get("loaded_as")), **options)
        elif kind == "urdf":
            path = Path(str(record.get("path")))
            if not path.is_file():
                raise ResultFileError(
                    f"{where} names the robot {path}, which is not there any more; give it with --robot PATH"
                )
            robot = load_robot(path, **options)
        else:
            raise ResultFileError(f"{where}: unknown robot kind {kind!r}")
        robot = _with_payloads(robot, record.get("payloads", []), where)
    except RobotError as exc:
        raise RobotError(f"{where}: {exc}") from None
    except (TypeError, ValueError, KeyError, ArithmeticError) as exc:  # bad options or parameters in the sidecar
        if isinstance(exc, MobmanError):
            raise
        raise ResultFileError(f"{where}: the robot entry cannot be loaded: {_first_line(exc)}") from None
    expected, found = record.get("urdf_sha256"), urdf_sha256(robot.urdf)
    if expected != found and source is None and not overrides:
        raise ResultFileError(
            f"the robot of {where} has changed: its URDF had SHA-256 {expected}, {robot.source} has {found}; "
            "give the robot with --robot to use it anyway"
        )
    return robot


def _with_payloads(robot: Any, payloads: Any, where: str) -> Any:
    """``robot`` carrying the payloads a sidecar lists (mass, link, com, inertia)."""
    from mobman.robot.payload import Payload, attach_payload

    if not isinstance(payloads, list) or not all(isinstance(p, dict) for p in payloads):
        raise ResultFileError(f"{where}: payloads must be a list of tables, got {shown(payloads)}")
    for p in payloads:
        robot = attach_payload(robot, Payload(float(p["mass"]), p.get("link"), tuple(p["com"]), tuple(p["inertia"])))
    return robot


def read_result(path: Path, robot: Any = None, required: tuple[str, ...] = ()) -> ResultFile:
    """Read a result file and its robot (from the sidecar, or ``robot`` when given).

    The time and coordinate columns must be there, plus ``required``. :func:`sidecar_robot` loads a robot
    from the sidecar with another path or other options.
    """
    path = Path(path)
    if not path.is_file():
        read_csv(path)  # the error says why it cannot be read
    doc = read_sidecar(path)
    if robot is None:
        if doc is None:
            raise ResultFileError(
                f"{path} has no sidecar {sidecar_path(path).name} naming its robot; give the robot with --robot"
            )
        robot = robot_from_record(doc["robot"], str(sidecar_path(path)))
    columns = layout(robot)
    needed = ("t", *columns.coordinates, *required)
    data = read_csv(path, tuple(dict.fromkeys(needed)))
    check_motion_columns(path, columns, data)
    return ResultFile(path, robot, columns, data)


def sidecar_robot(path: Path, source: str | None, overrides: dict[str, Any]) -> Any:
    """The robot of result file ``path`` with its path replaced by ``source`` and its load options by
    ``overrides``; None when neither is given (:func:`read_result` then loads the sidecar's own robot).

    Without a sidecar, ``source`` is loaded with ``overrides`` alone.
    """
    if source is None and not overrides:
        return None
    doc = read_sidecar(Path(path))
    if doc is None:
        if source is None:
            raise ResultFileError(
                f"{path} has no sidecar {sidecar_path(Path(path)).name} naming its robot; give the robot with --robot"
            )
        from mobman.robot.robot import load_robot

        return load_robot(source, **overrides)
    return robot_from_record(doc["robot"], str(sidecar_path(Path(path))), source, overrides)


def motion_columns(columns: Layout) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The columns of a result file that describe its motion: (bounded by :data:`MAX_MAGNITUDE`, only finite).

    Bounded: ``t``, the coordinates, their rates and the wheel angles and rates. Finite: the accelerations,
    the arm's jerks and the efforts (a file's efforts may be scaled far beyond the URDF's to test a replay).
    """
    bounded = ("t", *columns.coordinates, *(f"{c}_dot" for c in columns.coordinates), *WHEEL_COLUMNS,
               *(f"{w}_dot" for w in WHEEL_COLUMNS))  # fmt: skip
    finite = (*(f"{c}_ddot" for c in columns.coordinates), *(f"{a}_dddot" for a in columns.arm),
              *(f"{w}_ddot" for w in WHEEL_COLUMNS), *columns.efforts)  # fmt: skip
    return bounded, finite


def check_motion_columns(path: Path, columns: Layout, data: Mapping[str, NDArray[np.float64]]) -> None:
    """A :class:`ResultFileError` naming the column, the row (from 1, after the header) and the value of the first
    motion value (:func:`motion_columns`) that is not finite or is beyond :data:`MAX_MAGNITUDE`."""
    bounded, finite = motion_columns(columns)
    units = {"t": "s", **columns.units()}
    for names, limit in ((bounded, MAX_MAGNITUDE), (finite, np.inf)):
        for name in names:
            values = data.get(name)
            if values is None:
                continue
            bad = np.flatnonzero(~np.isfinite(values) | (np.abs(values) > limit))
            if bad.size:
                i = int(bad[0])
                value, unit = float(values[i]), units.get(name, "")
                t = float(data["t"][i])
                when = f" (t={t:.6g} s)" if name != "t" and np.isfinite(t) else ""
                what = "not finite" if not np.isfinite(value) else f"beyond {MAX_MAGNITUDE:g} {unit} in magnitude"
                raise ResultFileError(f"{path}: {name} is {what} at row {i + 1}{when}: {value!r}, not a motion")
