"""Will it slip or tip? The contact analysis of a motion, its result columns and summary lines.

:func:`analyse_contact` takes the torques of a motion (:func:`mobman.dynamics.inverse.torques`)
and returns a :class:`ContactResult`: the ground reaction and its ZMP
(:mod:`mobman.analysis.contact.wrench`), the tip-over margin against the support
polygon (:mod:`mobman.analysis.contact.geometry`), the normal loads and the drive
wheels' friction usage (:mod:`mobman.analysis.contact.loads`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mobman.analysis.contact.geometry import (
    ContactError,
    ContactGeometry,
    carried_points,
    caster_note,
    contact_geometry,
    convex_hull,
    signed_distance,
)
from mobman.analysis.contact.loads import LoadDistribution, minimum_norm_loads, wheel_traction
from mobman.analysis.contact.wheels import ideal_wheel_forces, skid_wheel_forces, wheel_frames
from mobman.analysis.contact.wrench import GroundWrench, force_angle_measure, ground_wrench, zero_moment_point
from mobman.dynamics.inverse import TorqueResult
from mobman.numbers import finite_number
from mobman.robot.robot import Robot

DEFAULT_MU = 0.8
"""Friction coefficient between the wheels and the ground when a scenario gives none [-]."""
MIN_MU = 1e-6
"""The smallest friction coefficient accepted [-]: real grounds are above 0.01, and the friction usage
demand / (mu N) overflows for a mu near the smallest floats (it would read as a wheel without load)."""
GROUND_KEYS = ("mu", "contacts")  # contacts: the robot's, read by mobman.files.scenario as a load option


@dataclass(frozen=True)
class ContactResult:
    """Ground contact along a motion (N samples, K contacts, W wheels); world frame unless stated.

    Attributes:
        t: (N,) times [s].
        pose: (N, 3) world (x, y, phi) of the root frame, in which the contacts are given [m, m, rad].
        geometry: the contacts and the support polygon (root frame) at the neutral configuration.
        wrench: ground reaction force [N] and moment about the centre of mass [N m], the centre of mass [m].
        zmp: (N, 2) zero-moment point on the ground [m]; NaN where the ground does not push (F_z <= 0).
        zmp_root: (N, 2) the same in the root frame (x ahead, y left) [m].
        tip_margin: (N,) signed distance of the ZMP to the support polygon's nearest edge [m];
            negative: the robot tips (-inf where it lifts off).
        force_angle: (N,) force-angle stability measure (Papadopoulos and Rey) [N rad]; negative: tips.
        normal: (N, K) normal load at each contact [N]; negative: that contact lifts off.
        longitudinal, lateral: (N, W) ground force on each wheel (``geometry.drive``) along its rolling direction
            and its axle [N] (:mod:`mobman.analysis.contact.wheels`; the left, right drive wheel ahead and to
            the left on a differential drive).
        friction_usage: (N, W) |F_t| / (mu N) of each wheel [-]; above 1: it slides.
        mu: the wheels' friction coefficient [-].
        points: (N, K, 2) the contacts at each sample, root frame [m] (steered wheels and casters move with their
            steering joints); None: fixed at ``geometry.points``.
        differential: the labels are a differential drive's (left, right drive wheel).
        sliding_friction: on a skid-steered base, its model's sideways sliding friction mu_lat [-]
            (:class:`mobman.robot.skid_friction.SkidFriction`), part of every wheel's force; None elsewhere. The
            usage is judged against ``mu``, the ground's grip, which it may not exceed (:func:`check_sliding_friction`).
    """

    t: NDArray[np.float64]
    pose: NDArray[np.float64]
    geometry: ContactGeometry
    wrench: GroundWrench
    zmp: NDArray[np.float64]
    zmp_root: NDArray[np.float64]
    tip_margin: NDArray[np.float64]
    force_angle: NDArray[np.float64]
    normal: NDArray[np.float64]
    longitudinal: NDArray[np.float64]
    lateral: NDArray[np.float64]
    friction_usage: NDArray[np.float64]
    mu: float
    points: NDArray[np.float64] | None = None
    differential: bool = True
    sliding_friction: float | None = None

    def to_world(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """(N, P, 2) world (x, y) [m] of points fixed in the root frame (P, 2), or given per sample (N, P, 2)."""
        c, s = np.cos(self.pose[:, 2])[:, None], np.sin(self.pose[:, 2])[:, None]
        pts = points if points.ndim == 3 else points[None]
        x, y = pts[..., 0], pts[..., 1]
        return np.stack([self.pose[:, :1] + c * x - s * y, self.pose[:, 1:2] + s * x + c * y], -1)

    def polygons(self) -> list[NDArray[np.float64]]:
        """The support polygon (P_i, 2) of every sample, root frame [m]."""
        if self.points is None:
            return [self.geometry.polygon] * len(self.t)
        return [convex_hull(p) for p in self.points]

    def polygon_world(self) -> NDArray[np.float64]:
        """(N, P, 2) the support polygon's vertices in the world at every sample [m] (for an animation overlay);
        a sample whose polygon has fewer vertices repeats its last one."""
        if self.points is None:
            return self.to_world(self.geometry.polygon)
        polys = self.polygons()
        size = max(len(p) for p in polys)
        padded = np.stack([np.vstack([p, np.repeat(p[-1:], size - len(p), 0)]) for p in polys])
        return self.to_world(padded)

    def wheel_name(self, k: int) -> str:
        """How the summary names wheel k: "left drive wheel" on a differential drive, else "wheel 'joint'"."""
        if self.differential:
            return f"{('left', 'right')[k]} drive wheel"
        return f"wheel {self.geometry.names[self.geometry.drive[k]]!r}"

    @property
    def min_tip_margin(self) -> tuple[float, float]:
        """Smallest tip-over margin [m] and its time [s]."""
        i = int(np.argmin(self.tip_margin))
        return float(self.tip_margin[i]), float(self.t[i])

    @property
    def max_friction_usage(self) -> tuple[float, float, int]:
        """Largest friction usage [-], its time [s] and the wheel (its index in ``geometry.drive``)."""
        i, k = np.unravel_index(int(np.argmax(self.friction_usage)), self.friction_usage.shape)
        return float(self.friction_usage[i, k]), float(self.t[i]), int(k)

    @property
    def tips(self) -> bool:
        """Does the ZMP leave the support polygon at some sample?"""
        return self.min_tip_margin[0] < 0.0

    @property
    def slides(self) -> bool:
        """Does a wheel need more than mu times its normal load at some sample?"""
        return self.max_friction_usage[0] > 1.0

    def violations(self) -> list[str]:
        """One sentence per broken margin (tips, slides), for a strict check; empty when the robot is safe."""
        out = []
        if self.tips:
            margin, at = self.min_tip_margin
            out.append(f"the robot tips: its ZMP leaves the support polygon by {-margin:.4g} m at t={at:.2f} s")
        if self.slides:
            usage, at, wheel = self.max_friction_usage
            if not math.isfinite(usage):
                load = float(self.normal[int(np.argmin(np.abs(self.t - at))), self.geometry.drive[wheel]])
                out.append(f"the {self.wheel_name(wheel)} lifts off: its normal load is {load:.4g} N "
                           f"at t={at:.2f} s while it must transmit traction")  # fmt: skip
                return out
            out.append(
                f"the {self.wheel_name(wheel)} slides: it needs {usage:.3g} times the friction "
                f"mu N (mu={self.mu:g}) at t={at:.2f} s"
            )
        return out


def analyse_contact(
    robot: Robot,
    result: TorqueResult,
    mu: float = DEFAULT_MU,
    distribution: LoadDistribution = minimum_norm_loads,
    geometry: ContactGeometry | None = None,
) -> ContactResult:
    """Ground reaction, ZMP, tip-over margin, normal loads and friction usage along ``result``'s motion.

    Every base: each wheel is a contact, steered wheels and casters where their steering puts them at each
    sample (:mod:`mobman.analysis.contact.wheels`), and the support polygon is that sample's.

    Args:
        robot: the robot the torques were computed for.
        result: :func:`mobman.dynamics.inverse.torques` of a motion.
        mu: friction coefficient of the wheels on the ground [-], positive.
        distribution: the load distribution rule over more than three contacts.
        geometry: the contacts (default: :func:`contact_geometry` of ``robot``).
    """
    mu = check_mu(mu, "mu")
    check_sliding_friction(robot, mu)
    geom = contact_geometry(robot) if geometry is None else geometry
    wrench = ground_wrench(robot, result)
    zmp = zero_moment_point(wrench, geom.ground_z)
    pose = result.motion.q[:, :3].copy()
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    rot = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (N, 2, 2) root -> world
    origin = pose[:, :2]
    zmp_root = np.einsum("nji,nj->ni", rot, zmp - origin)
    lifted = ~np.isfinite(zmp_root[:, 0])
    cop = np.where(lifted[:, None], 0.0, zmp_root)
    vertical = np.maximum(wrench.force[:, 2], 0.0)
    drive = list(geom.drive)
    frames = None if robot.is_differential else wheel_frames(robot, result)
    moving = frames is not None and any(w.steering is not None for w in (robot.base.wheels if robot.base else ()))
    if frames is not None and moving:
        points = np.repeat(geom.points[None, :, :2], len(pose), 0)
        points[:, drive] = frames.contact
        if any(geom.carriers):  # shapes on a steering joint's link turn with it (HSR's casters on its turntable)
            m = result.motion
            q, _, _ = robot.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
            carried, at = carried_points(robot, geom, q)
            points[:, carried] = at
        polys = [convex_hull(p) for p in points]
        margin = np.array([signed_distance(cop[i : i + 1], polys[i])[0] for i in range(len(pose))])
        beta = np.concatenate([
            force_angle_measure(_sample(wrench, i), (origin[i] + polys[i] @ rot[i].T)[None], geom.ground_z)
            for i in range(len(pose))
        ])  # fmt: skip
        normal = np.vstack([distribution(points[i], vertical[i : i + 1], cop[i : i + 1]) for i in range(len(pose))])
    else:
        points = None
        margin = signed_distance(cop, geom.polygon)
        polygon_world = origin[:, None, :] + np.einsum("nij,pj->npi", rot, geom.polygon)  # (N, P, 2)
        beta = force_angle_measure(wrench, polygon_world, geom.ground_z)
        normal = distribution(geom.points[:, :2], vertical, cop)
    margin = np.where(lifted, -np.inf, margin)
    wheel_normal = normal[:, drive]
    if frames is None:
        longitudinal, lateral = wheel_traction(robot, result, wheel_normal)
    elif robot.base_kind == "skid_steer":
        longitudinal, lateral = skid_wheel_forces(result)
    else:
        longitudinal, lateral = ideal_wheel_forces(robot, result, frames.world_axis)
    demand = np.hypot(longitudinal, lateral)
    capacity = mu * wheel_normal
    usage = np.divide(demand, capacity, out=np.full_like(demand, np.inf), where=capacity > 0)
    usage = np.where((capacity <= 0) & (demand == 0), 0.0, usage)
    return ContactResult(
        t=result.motion.t, pose=pose, geometry=geom, wrench=wrench, zmp=zmp, zmp_root=zmp_root,
        tip_margin=margin, force_angle=beta, normal=normal, longitudinal=longitudinal, lateral=lateral,
        friction_usage=usage, mu=mu, points=points, differential=robot.is_differential,
        sliding_friction=None if robot.skid is None else robot.skid.lateral_friction,
    )  # fmt: skip


def check_sliding_friction(robot: Robot, mu: float, where: str = "mu") -> None:
    """On a skid-steered base, its sideways sliding friction mu_lat may not exceed the ground's grip ``mu``
    (``where`` names it): one floor cannot hold a tyre sliding across it harder than it holds one that grips,
    and every wheel that slid would use more than its friction by construction. A :class:`ContactError`."""
    skid = getattr(robot, "skid", None)
    if skid is not None and skid.lateral_friction > mu:
        raise ContactError(
            f"skid_steer.lateral_friction = {skid.lateral_friction:g} is above {where} = {mu:g}: the floor's sliding "
            "friction cannot exceed its grip; give the ground's mu (its [ground] table) at least the lateral friction, "
            "or a smaller lateral_friction"
        )


def _sample(wrench: GroundWrench, i: int) -> GroundWrench:
    """Sample ``i`` of ``wrench`` as a one-sample wrench."""
    return GroundWrench(wrench.force[i : i + 1], wrench.moment[i : i + 1], wrench.com[i : i + 1], wrench.mass)


def check_mu(value: Any, where: str) -> float:
    """A friction coefficient of at least :data:`MIN_MU`, or a :class:`ContactError` naming ``where``."""
    try:
        mu = finite_number(value, where, positive=True, error=ContactError)
    except ContactError as exc:  # the same words for every bad value, with what was given
        got = str(exc).split(", got ", 1)[1] if ", got " in str(exc) else repr(value)
        raise ContactError(f"{where} must be a positive friction coefficient, got {got}") from None
    if mu < MIN_MU:
        raise ContactError(f"{where} is {mu:g}, below {MIN_MU:g}: no ground is that slippery (give mu >= {MIN_MU:g})")
    return mu


def parse_ground(table: Any) -> float:
    """The friction coefficient mu of a scenario's ``[ground]`` table (``None``: absent, :data:`DEFAULT_MU`)."""
    if table is None:
        return DEFAULT_MU
    if not isinstance(table, dict):
        raise ContactError(f"ground must be a table, got {type(table).__name__} {table!r}")
    for key in table:
        if key not in GROUND_KEYS:
            raise ContactError(f"unknown key ground.{key!r}; expected {', '.join(GROUND_KEYS)}")
    return check_mu(table.get("mu", DEFAULT_MU), "ground.mu")


def contact_columns(res: ContactResult) -> tuple[dict[str, NDArray[np.float64]], dict[str, str]]:
    """The result-file columns of a contact analysis, in file order, and their units."""
    cols: dict[str, NDArray[np.float64]] = {
        "zmp_x": res.zmp[:, 0],
        "zmp_y": res.zmp[:, 1],
        "tip_margin": res.tip_margin,
        "force_angle": res.force_angle,
    }
    units = {"zmp_x": "m", "zmp_y": "m", "tip_margin": "m", "force_angle": "N rad"}
    for k, name in enumerate(res.geometry.names):
        cols[f"normal_{name}"] = res.normal[:, k]
        units[f"normal_{name}"] = "N"
    labels = "lr" if res.differential else [res.geometry.names[k] for k in res.geometry.drive]
    for k, label in enumerate(labels):
        cols[f"friction_usage_{label}"] = res.friction_usage[:, k]
        units[f"friction_usage_{label}"] = "-"
    return cols, units


def _sliding(res: ContactResult) -> str:
    """What the friction line adds on a skid-steered base: the two coefficients and which judges the usage."""
    if res.sliding_friction is None:
        return ""
    return (f", the ground's grip, which judges the usage; mu_lat={res.sliding_friction:g}, the skid-steer "
            "model's sideways sliding friction, is part of each wheel's force")  # fmt: skip


def contact_summary(res: ContactResult) -> list[str]:
    """Summary lines: the smallest tip-over margin and friction reserve with their times, flagged when broken."""
    margin, at = res.min_tip_margin
    beta = float(np.min(res.force_angle))
    tip = "  !! TIPS" if res.tips else ""
    usage, when, wheel = res.max_friction_usage
    slide = "  !! SLIDES" if res.slides else ""
    lowest = float(np.min(res.normal))
    k = int(np.argmin(np.min(res.normal, axis=0)))
    return [
        f"tip-over margin (ZMP to support polygon edge): min {margin:.4f} m at t={at:.2f} s; "
        f"force-angle measure min {beta:.4g} N rad{tip}",
        f"friction (mu={res.mu:g}{_sliding(res)}): peak usage {usage:.3f} "
        f"({res.wheel_name(wheel).replace(' drive', '')}) "
        f"at t={when:.2f} s, "
        f"reserve {1.0 - usage:.3f}{slide}",
        f"lowest normal load {lowest:.2f} N at {res.geometry.names[k]}"
        + ("  (negative: that contact lifts off)" if lowest < 0 else ""),
        *([note] if (note := caster_note(res.geometry)) is not None else []),
    ]
