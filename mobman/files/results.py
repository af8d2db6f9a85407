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

On a base that is not a differential drive (:mod:`mobman.robot.bases`) the wheel columns are one per base
joint, named by the joint: ``<joint>_dot`` for every wheel and steering joint after the arm's jerks,
``tau_<joint>`` for each base motor before the arm's efforts, ``<joint>`` and ``<joint>_ddot`` in the extra
columns; ``lambda`` is the ground's total force across the platform along n(phi) [N] and ``residual`` the norm
|A(q) q_dot| of every wheel's no-slip rows [m/s]. The sidecar adds ``base`` (kind and joints).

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
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

import mobman.memory as memory
from mobman.errors import MobmanError, ResultFileError, RobotError, shown
from mobman.numbers import finite_number
from mobman.robot.units import ROOT_UNITS, units_of
from mobman.tolerances import SLIP_TOLERANCE

if TYPE_CHECKING:
    from mobman.dynamics.inverse import TorqueResult
    from mobman.robot.pinocchio_model import Robot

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

@dataclass(frozen=True)
class Layout:
    """The columns of a robot's result file, with their units and joints.

    Attributes:
        arm: column stem of each arm coordinate (``theta_1``... or URDF joint names).
        joints: the URDF joint of each arm coordinate.
        kinds: each arm joint's :meth:`mobman.robot.Robot.axis_kind` ("revolute", "prismatic"...).
        efforts: effort column of each actuator: ``tau_l``, ``tau_r``, then one per arm joint.
        wheels: the URDF joints of the left and right wheel (another base: its wheel joints).
        base: another base's joints (wheels, then steering joints): their columns are named by them; () on a
            differential drive (``theta_l``, ``theta_r``).
        motors: the base's motors (the first efforts) on another base.
    """

    arm: tuple[str, ...]
    joints: tuple[str, ...]
    kinds: tuple[str, ...]
    efforts: tuple[str, ...]
    wheels: tuple[str, ...]
    base: tuple[str, ...] = ()
    motors: tuple[str, ...] = ()

    @property
    def base_stems(self) -> tuple[str, ...]:
        """The base joints' column stems: ``theta_l``, ``theta_r`` on a differential drive, else the joint names."""
        return self.base if self.base else WHEEL_COLUMNS

    @property
    def coordinates(self) -> tuple[str, ...]:
        """x_F, y_F, phi, then the arm coordinates."""
        return (*COORDINATES, *self.arm)

    @property
    def rates(self) -> tuple[str, ...]:
        """The actuated rates in actuator order: wheel rates, then arm joint rates."""
        if self.base:
            return (*(f"{m}_dot" for m in self.motors), *(f"{a}_dot" for a in self.arm))
        return ("theta_l_dot", "theta_r_dot", *(f"{a}_dot" for a in self.arm))

    def units(self) -> dict[str, str]:
        """Unit of every column this layout defines."""
        out = {"t": "s"}
        units = (*(ROOT_UNITS[c] for c in COORDINATES), *(units_of(kind) for kind in self.kinds))
        for name, unit in zip(self.coordinates, units):
            out.update({name: unit.position, f"{name}_dot": unit.velocity, f"{name}_ddot": unit.acceleration})
            if name in self.arm:
                out[f"{name}_dddot"] = unit.jerk
        wheel = units_of("continuous")
        if self.base:
            for name in self.base:
                out.update({name: wheel.position, f"{name}_dot": wheel.velocity, f"{name}_ddot": wheel.acceleration})
            for name, unit in zip(self.efforts, (*(wheel for _ in self.motors), *units[3:])):
                out[name] = unit.effort
            out.update({"lambda": "N", "residual": "m/s", "x_E": "m", "y_E": "m", "z_E": "m", "fit_residual": "N, N m"})
            return out
        out.update({"theta_l_dot": wheel.velocity, "theta_r_dot": wheel.velocity})
        for name, unit in zip(self.efforts, (wheel, wheel, *units[3:])):
            out[name] = unit.effort
        out.update({"lambda": "N", "residual": "m/s", "x_E": "m", "y_E": "m", "z_E": "m"})
        out.update({"theta_l": wheel.position, "theta_r": wheel.position, "theta_l_ddot": wheel.acceleration,
                    "theta_r_ddot": wheel.acceleration})  # fmt: skip
        out["fit_residual"] = "N, N m"
        return out

    def column_joints(self) -> dict[str, str]:
        """The URDF joint behind each joint-specific column."""
        out = {}
        if self.base:
            for stem, joint, effort in zip(self.arm, self.joints, self.efforts[len(self.motors) :]):
                out.update({stem: joint, f"{stem}_dot": joint, f"{stem}_ddot": joint, f"{stem}_dddot": joint})
                out[effort] = joint
            for joint in self.base:
                out.update({joint: joint, f"{joint}_dot": joint, f"{joint}_ddot": joint})
            out.update({f"tau_{m}": m for m in self.motors})
            return out
        for stem, joint, effort in zip(self.arm, self.joints, self.efforts[2:]):
            out.update({stem: joint, f"{stem}_dot": joint, f"{stem}_ddot": joint, f"{stem}_dddot": joint})
            out[effort] = joint
        for side, joint, effort in zip("lr", self.wheels, self.efforts[:2]):
            out.update({f"theta_{side}": joint, f"theta_{side}_dot": joint, f"theta_{side}_ddot": joint})
            out[effort] = joint
        return out


def layout(robot: Robot) -> Layout:
    """The result-file layout of ``robot``: the paper's names for the paper's robot, URDF names otherwise."""
    joints = tuple(robot.arm_joints)
    kinds = tuple(robot.axis_kind(j) for j in joints)
    if not robot.is_differential:
        motors = robot.base_actuators
        efforts = (*(f"tau_{m}" for m in motors), *(f"tau_{j}" for j in joints))
        return Layout(joints, joints, kinds, efforts, tuple(w.joint for w in robot.wheels), robot.base_joints, motors)
    wheels = (robot.wheels[0].joint, robot.wheels[1].joint)
    if robot.params is not None:
        arm = tuple(f"theta_{i + 1}" for i in range(len(joints)))
        efforts = ("tau_l", "tau_r", *(f"tau_{i + 1}" for i in range(len(joints))))
    else:
        arm = joints
        efforts = ("tau_l", "tau_r", *(f"tau_{j}" for j in joints))
    return Layout(arm, joints, kinds, efforts, wheels)


def result_columns(result: TorqueResult, columns: Layout) -> dict[str, NDArray[np.float64]]:
    """A :class:`mobman.dynamics.inverse.TorqueResult` as named columns, in file order."""
    m = result.motion
    cols: dict[str, NDArray[np.float64]] = {"t": m.t}
    for i, name in enumerate(columns.coordinates):
        cols[name] = m.q[:, i]
        cols[f"{name}_dot"] = m.q_dot[:, i]
        cols[f"{name}_ddot"] = m.q_ddot[:, i]
    for i, name in enumerate(columns.arm):
        cols[f"{name}_dddot"] = m.joint_jerk[:, i]
    if columns.base:
        return _base_columns(result, columns, cols)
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


def _base_columns(
    result: TorqueResult, columns: Layout, cols: dict[str, NDArray[np.float64]]
) -> dict[str, NDArray[np.float64]]:
    """The columns after the motion's on a base that is not a differential drive (module docstring)."""
    for k, name in enumerate(columns.base):
        cols[f"{name}_dot"] = result.wheel_rate[:, k]
    for i, name in enumerate(columns.efforts):
        cols[name] = result.tau[:, i]
    cols["lambda"] = result.lam
    cols["residual"] = result.residual
    cols["x_E"], cols["y_E"], cols["z_E"] = result.end_effector.T
    for k, name in enumerate(columns.base):
        cols[name] = result.wheel_angle[:, k]
    for k, name in enumerate(columns.base):
        cols[f"{name}_ddot"] = result.wheel_acc[:, k]
    cols["fit_residual"] = result.fit_residual
    return cols


def csv_text(columns: Mapping[str, NDArray[np.float64]]) -> str:
    """CSV text of equal-length columns, each value in its shortest exact (round-trip) form."""
    names = list(columns)
    table = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    lines = [",".join(names)]
    lines.extend(",".join(map(repr, row)) for row in table.tolist())
    return "\n".join(lines) + "\n"


CSV_ROWS_PER_CHUNK = 65536
"""Rows formatted at a time by :func:`csv_chunks` (a few MB of text)."""


def csv_chunks(columns: Mapping[str, NDArray[np.float64]]) -> Iterator[str]:
    """The text of :func:`csv_text`, a block of rows at a time (a long file is never held whole as text)."""
    names = list(columns)
    yield ",".join(names) + "\n"
    arrays = [np.asarray(columns[n], dtype=float) for n in names]
    rows = len(arrays[0]) if arrays else 0
    for start in range(0, rows, CSV_ROWS_PER_CHUNK):
        table = np.column_stack([a[start : start + CSV_ROWS_PER_CHUNK] for a in arrays])
        yield "".join(",".join(map(repr, row)) + "\n" for row in table.tolist())


def urdf_sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def robot_record(robot: Robot) -> dict[str, Any]:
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
    if robot.given_limits:  # a scenario's [limits]: the file's limits are these (absent: the URDF's)
        record["limits"] = {name: dict(given.items()) for name, given in robot.given_limits}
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


def sidecar(
    robot: Robot,
    columns: Layout,
    names: list[str],
    extra_units: Mapping[str, str] | None = None,
    checks: Mapping[str, float] | None = None,
) -> str:
    """The JSON sidecar of a result file with columns ``names`` (in file order).

    ``checks``: the tolerances the file's motion was judged by where they are not mobman's defaults
    (``slip_tolerance`` [m/s], from a scenario's ``[check]``), so that a replay judges it alike.
    """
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
    if columns.base:
        doc["base"] = {"kind": robot.base_kind, "joints": list(columns.base), "motors": list(columns.motors)}
    if checks:
        doc["checks"] = dict(checks)
    return json.dumps(doc, indent=1) + "\n"


def sidecar_path(csv_path: Path) -> Path:
    return Path(csv_path).with_suffix(".json")


def result_files(
    stem: str,
    robot: Robot,
    columns: Mapping[str, NDArray[np.float64]],
    extra_units: Mapping[str, str] | None = None,
    checks: Mapping[str, float] | None = None,
) -> dict[str, str]:
    """``{stem}.csv`` and its sidecar ``{stem}.json`` (``checks``: see :func:`sidecar`)."""
    return {
        f"{stem}.csv": csv_text(columns),
        f"{stem}.json": sidecar(robot, layout(robot), list(columns), extra_units, checks),
    }


def file_checks(slip_tolerance: float) -> dict[str, float]:
    """The ``checks`` a sidecar records for a motion judged with ``slip_tolerance`` [m/s] (none at the default)."""
    return {} if slip_tolerance == SLIP_TOLERANCE else {"slip_tolerance": float(slip_tolerance)}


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
        inside = path / "result.csv"
        hint = f" (a run's folder: give its {inside})" if path.is_dir() and inside.is_file() else ""
        raise ResultFileError(f"cannot read {path}: it {what}{hint}")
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
            twice = sorted({h for h in header if header.count(h) > 1})
            if twice:
                raise ResultFileError(f"{path}: the header names the column(s) {names_list(twice)} more than once")
            missing = [c for c in required if c not in header]
            if missing:
                raise ResultFileError(f"{path} lacks the column(s) {names_list(missing)}")
            _check_table_memory(path, size, len(header))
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


def _check_table_memory(path: Path, size: int, columns: int) -> None:
    """Refuse a CSV whose table would need more memory than ``--max-memory``, before it is parsed.

    A value takes at least two bytes (a digit and a separator), so a file of ``size`` bytes holds at most
    size / 2 values; only a file that could pass the budget has its rows counted (its newlines, read in blocks).
    """
    if memory.table_bytes(size // 2, 1) <= memory.limit():
        return
    rows = 0
    with open(path, "rb") as fh:
        while block := fh.read(1 << 24):
            rows += block.count(b"\n")
    memory.check(memory.table_bytes(rows, columns), f"{rows} rows of {columns} columns of {shown(str(path))}")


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
    """A result file read back: its robot, its layout, its columns and the slip tolerance it was judged by [m/s]."""

    path: Path
    robot: Robot
    layout: Layout
    columns: dict[str, NDArray[np.float64]]
    slip_tolerance: float = SLIP_TOLERANCE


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
) -> Robot:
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
        robot = _with_limits(robot, record.get("limits", {}), where)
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


def _with_payloads(robot: Robot, payloads: Any, where: str) -> Robot:
    """``robot`` carrying the payloads a sidecar lists (mass, link, com, inertia)."""
    from mobman.robot.payload import Payload, attach_payload

    if not isinstance(payloads, list) or not all(isinstance(p, dict) for p in payloads):
        raise ResultFileError(f"{where}: payloads must be a list of tables, got {shown(payloads)}")
    for i, p in enumerate(payloads):
        key = f"{where}: payloads[{i}]"
        mass = finite_number(p.get("mass"), f"{key}.mass", magnitude=MAX_MAGNITUDE, error=ResultFileError)
        vectors = {name: p.get(name, [0.0] * size) for name, size in (("com", 3), ("inertia", 6))}
        for name, values in vectors.items():
            if not isinstance(values, list):
                raise ResultFileError(f"{key}.{name} must be a list of numbers, got {shown(values)}")
            vectors[name] = [
                finite_number(v, f"{key}.{name}[{j}]", magnitude=MAX_MAGNITUDE, error=ResultFileError)
                for j, v in enumerate(values)
            ]
        robot = attach_payload(robot, Payload(mass, p.get("link"), tuple(vectors["com"]), tuple(vectors["inertia"])))
    return robot


def _with_limits(robot: Robot, limits: Any, where: str) -> Robot:
    """``robot`` with the limits a sidecar lists ({actuator: {limit: value}}, from a scenario's ``[limits]``)."""
    from mobman.robot.pinocchio_model import LIMIT_NAMES, GivenLimits

    tables = limits.values() if isinstance(limits, dict) else ()
    if not isinstance(limits, dict) or not all(isinstance(t, dict) and set(t) <= set(LIMIT_NAMES) for t in tables):
        raise ResultFileError(f"{where}: limits must be a table of {{actuator: {{limit: value}}}}, got {shown(limits)}")
    bad = [v for t in tables for v in t.values() if isinstance(v, bool) or not isinstance(v, (int, float))]
    if bad:
        raise ResultFileError(f"{where}: a limit must be a number, got {shown(bad[0])}")
    return robot.with_limits({name: GivenLimits(**table) for name, table in limits.items()}) if limits else robot


def read_result(
    path: Path, robot: Robot | None = None, required: tuple[str, ...] = (), allow_inconsistent: bool = False
) -> ResultFile:
    """Read a result file and its robot (from the sidecar, or ``robot`` when given).

    The time and coordinate columns must be there, plus ``required``; positions and rates must agree
    (:func:`check_rates`) unless ``allow_inconsistent``. :func:`sidecar_robot` loads a robot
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
    if not allow_inconsistent:
        check_rates(path, columns, data)
    return ResultFile(path, robot, columns, data, _slip_tolerance(doc, str(sidecar_path(path))))


def _slip_tolerance(doc: dict[str, Any] | None, where: str) -> float:
    """The slip tolerance a sidecar records (``checks``), else :data:`mobman.tolerances.SLIP_TOLERANCE`."""
    checks = {} if doc is None else doc.get("checks", {})
    value = checks.get("slip_tolerance", SLIP_TOLERANCE) if isinstance(checks, dict) else None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
        raise ResultFileError(f"{where}: checks.slip_tolerance must be a positive number [m/s], got {shown(value)}")
    return float(value)


RATE_RTOL = 1e-3
"""How far a position may drift from the integral of its rate, relative to the largest change of that
position or of the integral over the file [-], beyond the rule's own error (:data:`RULE_ERROR`). The
integral is the corrected trapezoid rule (the trapezoid plus the first Euler-Maclaurin term), exact for
motions quartic between samples; mobman's own files agree with it to 1e-5 of their range or better where
their motion is smooth between samples."""
RATE_ATOL = 1e-6
"""The same, absolute [m or rad]: positions near rest."""
RULE_ERROR = 1 / 12
"""Where the acceleration jumps between two samples (a time-optimal law's s'' does; a caster's swivel, pulled
round from rest, takes its acceleration within milliseconds), the corrected trapezoid errs by up to
h^2 D / 12 over the step, D the jump (at most, when it is at an end of the step; h^2 D / 24 in its middle).
That much is allowed too, summed up to each row, with D the larger second difference of the accelerations at
the step's two ends, which sees such a jump (and is about h^2 |a''| where the motion is smooth: a smooth file
keeps about its 1e-3 of the range). A retimed caster base's swivel drifts by up to 0.7 of the sum (measured,
grid 1000)."""


def _integral(t: NDArray[np.float64], v: NDArray[np.float64], a: NDArray[np.float64]) -> NDArray[np.float64]:
    """int_t0^t v dt at every sample by the corrected trapezoid rule: h (v0 + v1) / 2 + h^2 (a0 - a1) / 12."""
    h = np.diff(t)
    steps = h * (v[:-1] + v[1:]) / 2 + h**2 * (a[:-1] - a[1:]) / 12
    return np.concatenate([[0.0], np.cumsum(steps)])


def _rule_error(t: NDArray[np.float64], a: NDArray[np.float64]) -> NDArray[np.float64]:
    """The corrected trapezoid's error allowed up to every sample (:data:`RULE_ERROR`), accelerations ``a``."""
    if len(t) < 3:
        return np.zeros(len(t))
    bend = np.abs(np.diff(a, 2))  # at the inner samples: a jump between two samples shows at both
    kink = np.maximum(np.append(bend[:1], bend), np.append(bend, bend[-1:]))  # the larger at the step's ends
    steps = RULE_ERROR * np.diff(t) ** 2 * kink
    return np.concatenate([[0.0], np.cumsum(np.where(np.isfinite(steps), steps, 0.0))])


def rate_drift(data: Mapping[str, NDArray[np.float64]], name: str) -> tuple[float, float, int] | None:
    """(|x - x0 - int x_dot dt|, the drift allowed there, the row) at the row that most exceeds what is allowed
    (or comes nearest) of a column and its ``_dot``; None without one.

    Accelerations come from ``name_ddot`` when the file has it, else from finite differences of the rate.
    """
    rate = data.get(f"{name}_dot")
    if rate is None or name not in data or len(data["t"]) < 2:
        return None
    t, x = data["t"], data[name]
    acc = data.get(f"{name}_ddot")
    if acc is None:
        acc = np.gradient(rate, t) if len(t) > 2 else np.zeros_like(rate)
    with np.errstate(all="ignore"):
        integral = _integral(t, rate, acc)
        drift = np.abs(x - x[0] - integral)
        drift = np.where(np.isfinite(drift), drift, np.inf)
        scale = max(float(np.ptp(x)), float(np.ptp(_integral(t, rate, np.zeros_like(rate)))))
        allowed = RATE_RTOL * scale + RATE_ATOL + _rule_error(t, acc)
        row = int(np.argmax(np.where(np.isfinite(drift), drift / allowed, np.inf)))
    return float(drift[row]), float(allowed[row]), row


def check_rates(path: Path, columns: Layout, data: Mapping[str, NDArray[np.float64]]) -> None:
    """Refuse a file whose positions are not the integrals of their rates (headers swapped, a column edited).

    Checked for the coordinates and the wheel angles that have a ``_dot`` column, within :data:`RATE_RTOL` and
    :data:`RATE_ATOL`; the message names the column, the drift, the row and how to replay it anyway.
    """
    for name in (*columns.coordinates, *columns.base_stems):
        found = rate_drift(data, name)
        if found is not None and found[0] > found[1]:
            drift, allowed, row = found
            which = (
                f"{name}, {name}_dot and {name}_ddot do not agree"
                if f"{name}_ddot" in data
                else (f"{name} is not the integral of {name}_dot")
            )
            raise ResultFileError(
                f"{path}: {which}: they differ by {drift:.4g} at row {row + 1} "
                f"(t={data['t'][row]:.6g} s), more than the {allowed:.3g} allowed; give --allow-inconsistent to use "
                "the file anyway"
            )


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
    stems = columns.base_stems
    bounded = ("t", *columns.coordinates, *(f"{c}_dot" for c in columns.coordinates), *stems,
               *(f"{w}_dot" for w in stems))  # fmt: skip
    finite = (*(f"{c}_ddot" for c in columns.coordinates), *(f"{a}_dddot" for a in columns.arm),
              *(f"{w}_ddot" for w in stems), *columns.efforts)  # fmt: skip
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
