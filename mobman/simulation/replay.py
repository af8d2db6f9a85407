"""Replay a result file of any robot: its efforts through the forward dynamics, open loop or tracked.

The file's columns come from :func:`mobman.files.results.layout` of its robot (the
sidecar names the robot), so the paper's files, TIAGo's and a URDF's given
by path replay alike, on every ideal base: a differential drive through
:mod:`mobman.simulation.forward`, a mecanum, steered or caster base through
:mod:`mobman.simulation.base_forward` (from the file's platform rates and base joints' states; a skid-steer
base is refused before anything is simulated). The replay starts from the file's first state (the
coordinates, the actuated rates and the wheel angles) and interpolates the
effort columns by a cubic spline (scipy's not-a-knot ``CubicSpline``): exact
for polynomial efforts of degree <= 3 and O(dt^4) for smooth ones; at a kink
(a soft-motion profile switching segments) the spline rounds the corner over
one step.

Verdicts (:meth:`Replay.report`): whether the motion follows the plan within
a tolerance (an open-loop replay of a 3-D arm under gravity amplifies every
integration error and diverges; ``track`` closes a PD loop about the plan, see
:mod:`mobman.simulation.tracking`), what saturation clipped, and why a motion that
slips in the file cannot be followed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mobman.errors import ResultFileError, SimulationError, limit_words
from mobman.files.results import Layout, ResultFile, names_list, result_files
from mobman.robot.robot import Robot
from mobman.simulation.base_forward import simulate_base
from mobman.simulation.forward import Simulation, SimulationOptions, effort_limits, simulate
from mobman.simulation.tracking import Reference, Tracking, motor_stems, scaled_gains
from mobman.tolerances import SLIP_TOLERANCE

Arr = NDArray[np.float64]
DIVERGENCE_TOL = 1e-3
"""Largest deviation from the plan [m or rad, per coordinate] a replay may show and still follow it."""
SLIP_HINT_TOL = SLIP_TOLERANCE
"""A file's no-slip residual above this [m/s] (as ``mobman torques`` warns) gets the drift hint, unless its
sidecar records the tolerance its motion was judged by (:attr:`mobman.files.results.ResultFile.slip_tolerance`)."""


def needed_columns(layout: Layout, tracked: bool) -> tuple[str, ...]:
    """Columns a replay reads beyond t and the coordinates: rates, efforts and the arm's accelerations.

    (The plan the replay is compared with, :class:`mobman.simulation.tracking.Reference`, needs the accelerations
    whether or not it is tracked; ``tracked`` is kept for callers that ask for tracking.)
    """
    needed = [*layout.rates, *layout.efforts, *(f"{a}_ddot" for a in layout.arm)]
    if layout.base:  # another base starts from the platform's rates and every base joint's state
        needed += [f"{c}_dot" for c in layout.coordinates]
        needed += [f"{j}{end}" for j in layout.base for end in ("", "_dot", "_ddot")]
    return tuple(dict.fromkeys(needed))


@dataclass(frozen=True)
class Replay:
    """A replayed result file.

    Attributes:
        robot, layout: the file's robot and its columns.
        planned: the file's columns.
        simulation: the simulated motion on the file's time grid.
        reference: the planned actuator motion (what ``dev_theta_l``... are measured against).
        gains: per-actuator (kp, kd) in SI units when tracked, else None.
        tolerance: the divergence tolerance [m or rad].
        saturate: whether efforts were clipped at their limits (the URDF's, or a scenario's ``[limits]``).
        source: the file's name for messages.
        slip_tolerance: the no-slip residual [m/s] beyond which the file's motion slips (its sidecar's).
    """

    robot: Robot
    layout: Layout
    planned: dict[str, Arr]
    simulation: Simulation
    reference: Reference
    gains: tuple[Arr, Arr] | None
    tolerance: float
    saturate: bool
    source: str
    slip_tolerance: float = SLIP_HINT_TOL

    def deviations(self) -> dict[str, Arr]:
        """dev_<coordinate> (simulated minus planned, on the file's samples) and dev_<motor> of the base's motors
        (dev_theta_l, dev_theta_r on a differential drive)."""
        sim = self.simulation
        out = {f"dev_{n}": sim.q[:, i] - self.planned[n] for i, n in enumerate(self.layout.coordinates)}
        motors = motor_stems(self.layout)
        planned = np.array([self.reference.at(float(s))[0][: len(motors)] for s in sim.t])
        for k, stem in enumerate(motors):
            out[f"dev_{stem}"] = sim.positions[:, k] - planned[:, k]
        return out

    def largest_deviation(self) -> tuple[float, str, float]:
        """Largest |simulated - planned| over the coordinates: (value [m or rad], coordinate, time [s])."""
        devs = self.deviations()
        name = max(self.layout.coordinates, key=lambda n: np.max(np.abs(devs[f"dev_{n}"])))
        k = int(np.argmax(np.abs(devs[f"dev_{name}"])))
        return float(abs(devs[f"dev_{name}"][k])), name, float(self.simulation.t[k])

    @property
    def diverges(self) -> bool:
        return self.largest_deviation()[0] > self.tolerance

    def verdict(self) -> str:
        value, name, at = self.largest_deviation()
        unit = self.layout.units()[name]
        what = "the tracked replay" if self.gains is not None else "the open-loop replay"
        if value > self.tolerance:
            if self.slip_hint() is not None:
                advice = "the planned motion slips: see the hint"
            elif self.gains is not None:
                advice = "raise the gains"
            else:
                advice = "replay with --track KP KD to simulate a controller"
            return (f"{what} diverges from the plan: largest deviation {value:.3g} {unit} in {name} at "
                    f"t={at:.3g} s (tolerance {self.tolerance:g}; {advice})")  # fmt: skip
        return f"{what} follows the plan: largest deviation {value:.3g} {unit} in {name} at t={at:.3g} s"

    def saturation(self) -> list[str]:
        """One line per clipped actuator (how long, the largest excess), or one line saying nothing was."""
        if not self.saturate:
            return []
        sim, t = self.simulation, self.simulation.t
        limits = effort_limits(self.robot)
        sources = [self.robot.actuator_limits(a).source("effort") for a in self.robot.actuators]
        weights = np.diff(t, prepend=t[0]) / 2 + np.diff(t, append=t[-1]) / 2
        units = self.layout.units()
        lines = []
        for k, (actuator, column) in enumerate(zip(self.robot.actuators, self.layout.efforts)):
            excess = np.abs(sim.tau_command[:, k]) - limits[k]
            clipped = excess > 0
            if not clipped.any():
                continue
            i = int(np.argmax(excess))
            u = units[column]
            lines.append(
                f"saturated: {actuator} clipped on {clipped.sum()} of {len(t)} samples ({weights[clipped].sum():.3g} s "
                f"between t={t[clipped][0]:.3g} and {t[clipped][-1]:.3g} s), largest excess {excess[i]:.4g} {u} over "
                f"{limit_words(sources[k])} {limits[k]:g} {u} at t={t[i]:.3g} s"
            )
        if lines:
            return lines
        given = [a for a, source in zip(self.robot.actuators, sources) if source != "URDF"]
        if not given:
            return ["saturation: no effort reached its URDF limit; nothing was clipped"]
        others = "; the others' from the URDF" if len(given) < len(sources) else ""
        return [f"saturation: no effort reached its limit ({', '.join(given)}: from [limits]{others}); nothing was "
                "clipped"]  # fmt: skip

    def slip_hint(self) -> str | None:
        """Why a file whose motion slips drifts in the replay (None when it does not slip)."""
        residual = self.planned.get("residual")
        if residual is None or not np.all(np.isfinite(residual)):
            return None
        k = int(np.argmax(np.abs(residual)))
        if abs(residual[k]) <= self.slip_tolerance:
            return None
        return (f"hint: the planned motion makes the wheels slip (no-slip residual {abs(residual[k]):.3g} m/s at "
                f"t={self.simulation.t[k]:.3g} s); the replay rolls without slipping, so it cannot follow that "
                "motion and drifts from it: plan a motion that satisfies Eq. (11) (mobman paper --platform "
                "feasible)")  # fmt: skip

    def tracking_table(self) -> str:
        """Per actuator: largest tracking error (and, when tracked, the gains and the feedback effort)."""
        sim, devs, units = self.simulation, self.deviations(), self.layout.units()
        stems = (*motor_stems(self.layout), *self.layout.arm)
        width = max(22, *(len(a) + 1 for a in self.robot.actuators))
        head = f"{'actuator':<{width}} {'largest |error|':>16} {'at t [s]':>8}"
        if self.gains is not None:
            head += f" {'kp [SI]':>10} {'kd [SI]':>10} {'largest |feedback|':>19} {'at t [s]':>8}"
        lines = [head]
        for k, (actuator, stem, effort) in enumerate(zip(self.robot.actuators, stems, self.layout.efforts)):
            err = np.abs(devs[f"dev_{stem}"])
            i = int(np.argmax(err))
            line = f"{actuator:<{width}} {err[i]:>9.3g} {units[stem]:<6} {sim.t[i]:>8.3g}"
            if self.gains is not None:
                fb = np.abs(sim.tau_feedback[:, k])
                j = int(np.argmax(fb))
                kp, kd = self.gains[0][k], self.gains[1][k]
                line += f" {kp:>10.4g} {kd:>10.4g} {fb[j]:>11.3g} {units[effort]:<7} {sim.t[j]:>8.3g}"
            lines.append(line)
        return "\n".join(lines)

    def report(self) -> list[str]:
        """The lines ``mobman simulate`` prints and keeps in summary.txt."""
        sim = self.simulation
        lines = [
            f"simulated {sim.t[-1] - sim.t[0]:g} s of {self.source} on {self.robot.name} ({len(sim.t)} samples, "
            f"{sim.evaluations} right-hand-side evaluations"
            + (", tracked: PD about the plan" if self.gains is not None else ", open loop")
            + (", efforts saturated" if self.saturate else "")
            + ")",
            self.verdict(),
        ]
        lines += self.saturation()
        hint = self.slip_hint()
        if hint:
            lines.append(hint)
        lines.append(f"largest wheel-slip residual of the replay {np.max(sim.residual):.3g} m/s")
        lines.append(self.tracking_table())
        return lines

    def columns(self) -> dict[str, Arr]:
        """The simulated motion in the result-file columns, plus deviations, energies and efforts."""
        from mobman.dynamics.inverse import end_effector_positions

        sim, lay = self.simulation, self.layout
        cols: dict[str, Arr] = {"t": sim.t}
        for i, name in enumerate(lay.coordinates):
            cols[name], cols[f"{name}_dot"], cols[f"{name}_ddot"] = sim.q[:, i], sim.q_dot[:, i], sim.q_ddot[:, i]
        base = lay.base_stems
        for k, name in enumerate(base):
            cols[f"{name}_dot"] = sim.wheel_rate[:, k]
        for k, name in enumerate(lay.efforts):
            cols[name] = sim.tau[:, k]
        phi, qd = sim.q[:, 2], sim.q_dot
        if lay.base:  # the wheel rows' residual |A v| (the file's residual column on such a base)
            cols["residual"] = sim.residual
        else:
            cols["residual"] = qd[:, 0] * np.sin(phi) - qd[:, 1] * np.cos(phi) + self.robot.reference_offset * qd[:, 2]
        cols["x_E"], cols["y_E"], cols["z_E"] = end_effector_positions(self.robot, sim.q).T
        for k, name in enumerate(base):
            cols[name] = sim.wheel_angle[:, k]
        cols["wheel_residual"] = sim.residual
        cols["kinetic_energy"] = sim.kinetic_energy
        cols.update(self.deviations())
        if self.gains is not None:
            for k, name in enumerate(lay.efforts):
                cols[f"feedback_{name}"] = sim.tau_feedback[:, k]
        if self.saturate:
            for k, name in enumerate(lay.efforts):
                cols[f"command_{name}"] = sim.tau_command[:, k]
        return cols

    def extra_units(self) -> dict[str, str]:
        """Units of the columns a replay adds to the layout's."""
        units = self.layout.units()
        out = {"wheel_residual": "m/s", "kinetic_energy": "J"}
        out.update({f"dev_{m}": "rad" for m in motor_stems(self.layout)})
        out.update({f"dev_{n}": units[n] for n in self.layout.coordinates})
        for name in self.layout.efforts:
            out[f"feedback_{name}"] = out[f"command_{name}"] = units[name]
        return out

    def files(self) -> dict[str, str]:
        """simulated.csv, its sidecar simulated.json and summary.txt."""
        files = result_files("simulated", self.robot, self.columns(), self.extra_units())
        doc = json.loads(files["simulated.json"])
        joints = self.layout.column_joints()
        for name, entry in doc["columns"].items():
            base = name.split("_", 1)[1] if name.startswith(("dev_", "feedback_", "command_")) else None
            if base in joints:
                entry["joint"] = joints[base]
        files["simulated.json"] = json.dumps(doc, indent=1) + "\n"
        files["summary.txt"] = "\n".join(self.report()) + "\n"
        return files


def stiff_gains_hint(track: tuple[float, float] | None, t: Arr) -> str | None:
    """Why a tracked replay failed where its loops are faster than the file's samples: each loop's natural
    frequency sqrt(KP) [rad/s] or damping rate KD [1/s] above 1 / (the shortest sample step), else None."""
    if track is None:
        return None
    kp, kd = track
    rate = 1.0 / float(np.min(np.diff(t)))
    if max(np.sqrt(kp), kd) <= rate:
        return None
    return (f"--track {kp:g} {kd:g} gives every loop a natural frequency sqrt(KP) = {np.sqrt(kp):.3g} rad/s and a "
            f"damping rate KD = {kd:.3g} /s, beyond 1 / the file's shortest sample step ({rate:.3g} /s): gains this "
            "high make the replay stiff; lower them")  # fmt: skip


def replay(
    result: ResultFile,
    options: SimulationOptions = SimulationOptions(),  # noqa: B008 (frozen)
    track: tuple[float, float] | None = None,
    tolerance: float = DIVERGENCE_TOL,
) -> Replay:
    """Simulate the effort columns of a result file from its first state, on its time grid.

    Args:
        track: (KP [1/s^2], KD [1/s]) to add PD feedback about the planned motion
            (inertia-scaled, see :mod:`mobman.simulation.tracking`); None: open loop.
        tolerance: the divergence verdict's tolerance [m or rad].
    """
    from scipy.interpolate import CubicSpline

    from mobman.motion import check_times
    from mobman.simulation.base_forward import require_ideal

    require_ideal(result.robot)

    robot, lay, columns, source = result.robot, result.layout, result.columns, str(result.path)
    missing = [c for c in ("t", *lay.coordinates, *needed_columns(lay, track is not None)) if c not in columns]
    if missing:
        raise ResultFileError(f"{source} lacks the column(s) {names_list(missing)}")
    try:
        t = check_times(columns["t"])
    except ValueError as exc:
        raise ResultFileError(f"{source}: {exc}") from None
    for name in ("t", *lay.coordinates, *needed_columns(lay, track is not None)):
        bad = np.flatnonzero(~np.isfinite(columns[name]))
        if bad.size:
            raise ResultFileError(f"{source}: {name} is not finite at t={t[bad[0]]} s")
    tau = np.column_stack([columns[c] for c in lay.efforts])
    try:
        spline = CubicSpline(t, tau, axis=0) if len(t) >= 4 else None
    except ValueError:  # values so large that the spline's slopes overflow
        k = int(np.argmax(np.max(np.abs(tau), axis=0)))
        i = int(np.argmax(np.abs(tau[:, k])))
        raise ResultFileError(
            f"{source}: {lay.efforts[k]} is {tau[i, k]:.4g} at t={t[i]:.6g} s, too large to interpolate between "
            "samples (its slopes overflow)"
        ) from None

    def torque(time: float) -> Arr:
        if spline is None:
            return np.array([np.interp(time, t, tau[:, k]) for k in range(tau.shape[1])])
        return spline(np.clip(time, t[0], t[-1]))

    q0 = np.array([columns[c][0] for c in lay.coordinates])
    nu0 = np.array([columns[c][0] for c in lay.rates])
    stems = lay.base_stems
    angles0 = np.array([columns[c][0] if c in columns else 0.0 for c in stems])
    reference = Reference(columns, lay)
    gains, feedback = None, None
    if track is not None:
        zeros, none = np.zeros((1, len(q0))), np.zeros((1, len(stems)))
        q_full = robot.full_state(q0[None], zeros, zeros, angles0[None], none, none)[0][0]
        gains = scaled_gains(robot, q_full, *track)
        feedback = Tracking(gains[0], gains[1], reference)
    try:
        if lay.base:
            q_dot0 = np.array([columns[f"{c}_dot"][0] for c in lay.coordinates])
            rates0 = np.array([columns[f"{c}_dot"][0] for c in stems])
            sim = simulate_base(robot, torque, t, q0, q_dot0, angles0, rates0, options, feedback)
        else:
            sim = simulate(robot, torque, t, q0, nu0, angles0, options, feedback)
    except SimulationError as exc:
        hint = stiff_gains_hint(track, t)
        if hint is None:
            raise
        error = SimulationError(f"{str(exc).rstrip('.')}; {hint}")
        vars(error).update(vars(exc))  # a spent budget's time, option and limit
        raise error from exc
    return Replay(robot, lay, dict(columns), sim, reference, gains, tolerance, options.saturate, source,
                  result.slip_tolerance)  # fmt: skip
