"""URDFs of wheeled bases written by the tests: mecanum, skid-steer, powered steered casters, off-centred casters, car.

Each reproduces the structure of a real base (never its file) with numbers a closed-form test can use:

- :func:`mecanum_urdf`: four mecanum wheels like TIAGo Pro's omni base: a fixed mount per wheel turned by
  +-90 degrees about z, the wheel joint ``continuous`` about its own z axis (the joint frame turned by rpy so
  that every axle points along the base's +y), a collision cylinder along that z, no roller links (the URDF
  cannot say the roller angle); an arm on top.
- :func:`skid_steer_urdf`: four fixed wheels on two axles (front and rear), every wheel joint ``continuous``
  about +y on the base, each with a transmission; an arm on top.
- :func:`caster_pr2_urdf`: four powered casters like PR2's: a ``continuous`` rotation joint about z at
  (+-x, +-y) from the base, carrying two wheel joints (``continuous`` about +y) at +-``wheel_offset_y`` on
  the rotation link, their axles ``caster_offset`` behind the rotation axis (0 on PR2); a transmission on
  every rotation and wheel joint (the wheels' reductions mirrored, reflect = +-1); the root ``base_footprint``
  on the ground with ``base_link`` above it on a fixed joint, a prismatic torso and an arm.
- :func:`offset_caster_urdf`: a differential drive (two driven wheels at x = 0) with two passive off-centred
  casters (a swivel about z, its wheel ``caster_offset`` behind it); ``powered=True`` makes it a base on
  four off-centred casters with a transmission on every swivel and wheel.
- :func:`rocker_urdf`: four fixed wheels like Ridgeback's, the front pair on an unpowered roll rocker.
- :func:`steered_beside_urdf`: four powered steering joints, each carrying one wheel beside its axis (MPO-700).
- :func:`car_urdf`: a car: a driven rear axle and two steered front wheels (a ``revolute`` steering joint
  about z carrying the wheel joint), transmissions on the rear wheels and the steering joints.
- :func:`turntable_urdf`: a turntable like Toyota HSR's base: a powered ``continuous`` joint about z at the root's
  origin carrying the two driven wheels ``caster_offset`` behind it and two ball casters ahead (each ball below
  three ``continuous`` joints about x, y and z, a collision sphere), the body and an arm on the root link.

The wheels' lowest points lie on z = 0 of the root link (the ground) in every one. The numbers are the
fields of :class:`Base`; :meth:`Base.wheel_centres` gives the wheel centres a test needs.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

HALF_PI = math.pi / 2
ARM_JOINTS = ("arm_1_joint", "arm_2_joint", "arm_3_joint")
"""The arm's joints (yaw, pitch, pitch) on every base here that carries one."""


@dataclass(frozen=True)
class Base:
    """The numbers of a base built here [m, kg].

    Attributes:
        radius: wheel radius r; wheel_width: its width.
        wheelbase: distance between the front and rear axles (or caster rotation axes) along x.
        track: distance between the left and right wheel centres (or caster rotation axes) along y.
        body_mass: the base link's mass, its centre of mass at (body_com_x, 0, body_com_z) from the root.
        wheel_mass: every wheel's mass (a solid cylinder's inertia about its axle, m r^2 / 2).
        caster_offset: how far behind its swivel (rotation) axis a caster's axle lies (0: a centred caster).
        wheel_offset_y: PR2-like casters: each of a caster's two wheels lies this far either side of its axis.
        caster_mass: a caster's swivel (rotation) link mass; caster_radius: a passive caster's wheel radius.
        x_offset: where the axles' (or casters') middle lies along x from the root link's origin.
        arm: True puts the three-joint arm (:data:`ARM_JOINTS`) on top.
    """

    radius: float = 0.08
    wheel_width: float = 0.05
    wheelbase: float = 0.5
    track: float = 0.44
    body_mass: float = 30.0
    body_com_x: float = 0.0
    body_com_z: float = 0.2
    wheel_mass: float = 1.0
    caster_offset: float = 0.0
    wheel_offset_y: float = 0.049
    caster_mass: float = 2.0
    caster_radius: float = 0.05
    x_offset: float = 0.0
    arm: bool = True

    def wheel_centres(self) -> dict[str, tuple[float, float, float]]:
        """Front/rear, left/right corners (x, y, z) of the four wheels or casters' axes in the root frame [m]."""
        half_x, half_y = self.wheelbase / 2, self.track / 2
        return {f"{fr}_{side}": (self.x_offset + sx * half_x, sy * half_y, self.radius)
                for fr, sx in (("front", 1), ("rear", -1)) for side, sy in (("left", 1), ("right", -1))}  # fmt: skip


def inertial(mass: float, ixx: float, iyy: float, izz: float, xyz: str = "0 0 0") -> str:
    return (f'<inertial><origin xyz="{xyz}"/><mass value="{mass!r}"/>'
            f'<inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{iyy!r}" iyz="0" izz="{izz!r}"/></inertial>')  # fmt: skip


def cylinder_inertial(mass: float, radius: float, width: float, axis: str) -> str:
    """A solid cylinder's inertia about its centre, its axis along ``axis`` ("y" or "z") of the link."""
    spin, across = mass * radius**2 / 2, mass * (3 * radius**2 + width**2) / 12
    return inertial(mass, across, spin, across) if axis == "y" else inertial(mass, across, across, spin)


def cylinder(radius: float, width: float, rpy: str) -> str:
    return f'<origin rpy="{rpy}"/><geometry><cylinder radius="{radius!r}" length="{width!r}"/></geometry>'


def link(name: str, body: str = "", collision: str | None = None) -> str:
    shape = "" if collision is None else f"<collision>{collision}</collision><visual>{collision}</visual>"
    return f'<link name="{name}">{body}{shape}</link>'


def joint(name: str, kind: str, parent: str, child: str, xyz: str, axis: str = "0 1 0", rpy: str = "0 0 0",
          limit: str = '<limit effort="10" velocity="20"/>') -> str:  # fmt: skip
    limit = limit if kind != "fixed" else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{limit}</joint>')  # fmt: skip


def transmission(joint_name: str, reduction: float = 1.0) -> str:
    return (f'<transmission name="{joint_name}_trans"><type>transmission_interface/SimpleTransmission</type>'
            f'<joint name="{joint_name}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>'
            f'<actuator name="{joint_name}_motor"><mechanicalReduction>{reduction!r}</mechanicalReduction>'
            f"</actuator></transmission>")  # fmt: skip


def body(b: Base, name: str = "base_link", z: float = 0.0) -> str:
    """The base's box-shaped body (its collision box clear of the ground), inertia of a 0.6 x 0.4 x 0.2 box."""
    m = b.body_mass
    box = f'<origin xyz="0 0 {b.body_com_z - z!r}"/><geometry><box size="0.6 0.4 0.2"/></geometry>'
    inertia = inertial(m, m * 0.2 / 12, m * 0.4 / 12, m * 0.52 / 12, f"{b.body_com_x!r} 0 {b.body_com_z - z!r}")
    return link(name, inertia, box)


def arm(parent: str, xyz: str) -> str:
    """A three-joint arm (yaw, pitch, pitch; 2, 2 and 1 kg) mounted at ``xyz`` on ``parent``."""
    parts = [
        link("arm_1_link", inertial(2.0, 0.01, 0.01, 0.01, "0 0 0.1")),
        joint("arm_1_joint", "revolute", parent, "arm_1_link", xyz, "0 0 1", limit=_arm_limit(4.0)),
        link("arm_2_link", inertial(2.0, 0.005, 0.03, 0.03, "0.2 0 0")),
        joint("arm_2_joint", "revolute", "arm_1_link", "arm_2_link", "0 0 0.2", limit=_arm_limit(25.0)),
        link("arm_3_link", inertial(1.0, 0.002, 0.01, 0.01, "0.15 0 0")),
        joint("arm_3_joint", "revolute", "arm_2_link", "arm_3_link", "0.4 0 0", limit=_arm_limit(6.0)),
    ]
    return "".join(parts)


def _arm_limit(effort: float) -> str:
    return f'<limit lower="-3" upper="3" effort="{effort!r}" velocity="1.5"/>'


HEADER = "<!-- written by tests/support/base_urdfs.py (python -m tests.support.base_urdfs): a test base of mobman's -->"


def robot(name: str, *parts: str) -> str:
    """The URDF document, one top-level element (link, joint, transmission, comment) a line."""
    body = re.sub(r"(<link |<joint name=\"[^\"]*\" type=|<transmission |<!--)", r"\n  \1", "".join(parts))
    return f'<?xml version="1.0"?>\n{HEADER}\n<robot name="{name}">{body}\n</robot>\n'


def _fixed_wheel(b: Base, name: str, parent: str, xyz: tuple[float, float, float]) -> str:
    """A wheel joint ``continuous`` about +y at ``xyz``, a cylinder along y (rpy = pi/2 about x)."""
    wheel = link(f"{name}_link", cylinder_inertial(b.wheel_mass, b.radius, b.wheel_width, "y"),
                 cylinder(b.radius, b.wheel_width, f"{HALF_PI!r} 0 0"))  # fmt: skip
    x, y, z = xyz
    return wheel + joint(f"{name}_joint", "continuous", parent, f"{name}_link", f"{x!r} {y!r} {z!r}")


def mecanum_urdf(b: Base = Base(), roller_note: bool = True) -> str:
    """Four mecanum wheels like TIAGo Pro's omni base (module docstring), the arm on the body's top.

    A left wheel's mount is turned +90 degrees about z and its joint frame by rpy (-pi/2, 0, -pi/2), a right
    wheel's -90 degrees and (-pi/2, 0, pi/2): every wheel's joint axis z then points along the base's +y. The
    mounts place the wheel centres at :meth:`Base.wheel_centres` (the mount 0.05 m inside the wheel).
    ``roller_note`` adds an XML comment saying the rollers are at 45 degrees (a comment: nothing a loader reads).
    """
    parts = [body(b)]
    inset = 0.05
    for corner, (x, y, z) in b.wheel_centres().items():
        left = y > 0
        mount, wheel = f"mount_{corner}", f"wheel_{corner}"
        mount_y = y - inset if left else y + inset
        parts.append(link(f"{mount}_link"))
        parts.append(joint(f"{mount}_joint", "fixed", "base_link", f"{mount}_link", f"{x!r} {mount_y!r} {z!r}",
                           rpy=f"0 0 {HALF_PI if left else -HALF_PI!r}"))  # fmt: skip
        parts.append(link(f"{wheel}_link", cylinder_inertial(b.wheel_mass, b.radius, b.wheel_width, "z"),
                          cylinder(b.radius, b.wheel_width, "0 0 0")))  # fmt: skip
        rpy = f"{-HALF_PI!r} 0 {-HALF_PI if left else HALF_PI!r}"
        parts.append(joint(f"{wheel}_joint", "continuous", f"{mount}_link", f"{wheel}_link", f"{inset!r} 0 0",
                           axis="0 0 1", rpy=rpy))  # fmt: skip
    if roller_note:
        parts.append("<!-- mecanum wheels, rollers at 45 degrees in the X arrangement -->")
    if b.arm:
        parts.append(arm("base_link", f"0 0 {b.body_com_z + 0.1!r}"))
    return robot("mecanum_arm", *parts)


def skid_steer_urdf(b: Base = Base()) -> str:
    """Four fixed wheels on two axles, each joint ``continuous`` about +y with a transmission; the arm on top."""
    parts = [body(b)]
    for corner, centre in b.wheel_centres().items():
        parts.append(_fixed_wheel(b, f"wheel_{corner}", "base_link", centre))
        parts.append(transmission(f"wheel_{corner}_joint"))
    if b.arm:
        parts.append(arm("base_link", f"0 0 {b.body_com_z + 0.1!r}"))
    return robot("skid_steer_arm", *parts)


def rocker_urdf(b: Base = Base(), rocker_transmission: bool = False) -> str:
    """Four fixed wheels like Ridgeback's: the rear pair on a fixed axle link, the front pair on a rocker that rolls
    about x (``revolute``, +-5 degrees, effort and velocity 0, no transmission: a suspension), a transmission on
    every wheel; no arm. ``rocker_transmission`` gives the rocker a motor (it is then a powered joint)."""
    parts = [body(b)]
    for end, sx in (("front", 1), ("rear", -1)):
        x = b.x_offset + sx * b.wheelbase / 2
        kind = "revolute" if end == "front" else "fixed"
        limit = '<limit lower="-0.0873" upper="0.0873" effort="0" velocity="0"/>'
        parts.append(link(f"{end}_rocker_link", inertial(2.0, 0.05, 0.01, 0.05)))
        parts.append(joint(f"{end}_rocker", kind, "base_link", f"{end}_rocker_link", f"{x!r} 0 {b.radius!r}",
                           axis="1 0 0", limit=limit))  # fmt: skip
        for side, sy in (("left", 1), ("right", -1)):
            parts.append(_fixed_wheel(b, f"{end}_{side}_wheel", f"{end}_rocker_link", (0.0, sy * b.track / 2, 0.0)))
            parts.append(transmission(f"{end}_{side}_wheel_joint"))
    if rocker_transmission:
        parts.append(transmission("front_rocker"))
    return robot("rocker_base", *parts)


CASTER_REDUCTION = 624 / 35 * 80 / 18
"""A caster motor's reduction [-] (the order of PR2's: a few tens)."""


def caster_pr2_urdf(b: Base = Base(wheelbase=0.4492, track=0.4492, radius=0.0748, wheel_width=0.034,
                                   wheel_mass=0.44, caster_mass=3.47), footprint_z: float = 0.051) -> str:  # fmt: skip
    """Four powered casters, two wheels each, like PR2's base (module docstring); a torso and the arm on top.

    The root ``base_footprint`` is on the ground; ``base_link`` is ``footprint_z`` above it; each caster's
    rotation joint lies at (+-wheelbase / 2, +-track / 2) at the wheels' axle height, its wheels' axles
    ``caster_offset`` behind it (along the rotation link's -x). The default numbers are PR2's order
    (casters 0.2246 m from the centre each way, 0.0748 m wheels 0.049 m either side of the axis).
    """
    parts = [link("base_footprint"), body(b, z=footprint_z),
             joint("base_footprint_joint", "fixed", "base_footprint", "base_link", f"0 0 {footprint_z!r}")]  # fmt: skip
    for corner, (x, y, z) in b.wheel_centres().items():
        name = {"front_left": "fl", "front_right": "fr", "rear_left": "bl", "rear_right": "br"}[corner]
        hub = f"{name}_caster_rotation"
        parts.append(link(f"{hub}_link", inertial(b.caster_mass, 0.012, 0.015, 0.012, "0 0 0.07")))
        parts.append(joint(f"{hub}_joint", "continuous", "base_link", f"{hub}_link",
                           f"{x!r} {y!r} {z - footprint_z!r}", axis="0 0 1",
                           limit='<limit effort="6.5" velocity="10"/>'))  # fmt: skip
        parts.append(transmission(f"{hub}_joint", -CASTER_REDUCTION))
        for suffix, reflect in (("l", 1), ("r", -1)):
            wheel = f"{name}_caster_{suffix}_wheel"
            parts.append(_fixed_wheel(b, wheel, f"{hub}_link", (-b.caster_offset, reflect * b.wheel_offset_y, 0.0)))
            parts.append(transmission(f"{wheel}_joint", reflect * CASTER_REDUCTION))
    parts.append(link("torso_lift_link", inertial(10.0, 0.2, 0.2, 0.05, "0 0 0.2")))
    parts.append(joint("torso_lift_joint", "prismatic", "base_link", "torso_lift_link", "-0.05 0 0.74", "0 0 1",
                       limit='<limit lower="0" upper="0.31" effort="1000" velocity="0.013"/>'))  # fmt: skip
    parts.append(transmission("torso_lift_joint"))
    if b.arm:
        parts.append(arm("torso_lift_link", "0 0 0.3"))
    return robot("caster_pr2", *parts)


def steered_beside_urdf(b: Base = Base(arm=False), right_yaw: float = math.pi, beside: float = 0.045) -> str:
    """Four powered steering joints like Neobotix MPO-700's: a ``continuous`` joint about z at each corner of
    :meth:`Base.wheel_centres`, its one wheel ``beside`` inward along the axle (on the steering link's y), the
    right wheels' joints turned by rpy (0, 0, ``right_yaw``) (MPO-700 writes 3.14), every joint with a
    transmission."""
    parts = [body(b)]
    for corner, (x, y, z) in b.wheel_centres().items():
        side = 1.0 if y > 0 else -1.0
        steer, wheel = f"steer_{corner}", f"wheel_{corner}"
        parts.append(link(f"{steer}_link", inertial(b.caster_mass, 0.01, 0.01, 0.01)))
        parts.append(joint(f"{steer}_joint", "continuous", "base_link", f"{steer}_link",
                           f"{x!r} {y + side * beside!r} {z!r}", axis="0 0 1"))  # fmt: skip
        parts.append(transmission(f"{steer}_joint"))
        parts.append(link(f"{wheel}_link", cylinder_inertial(b.wheel_mass, b.radius, b.wheel_width, "y"),
                          cylinder(b.radius, b.wheel_width, f"{HALF_PI!r} 0 0")))  # fmt: skip
        yaw = right_yaw if side < 0 else 0.0
        parts.append(joint(f"{wheel}_joint", "continuous", f"{steer}_link", f"{wheel}_link",
                           f"0 {-side * beside!r} 0", rpy=f"0 0 {yaw!r}"))  # fmt: skip
        parts.append(transmission(f"{wheel}_joint"))
    return robot("steered_beside", *parts)


def _caster(b: Base, name: str, x: float, y: float, powered: bool) -> str:
    """An off-centred caster: a swivel ``continuous`` about z at (x, y), its wheel ``caster_offset`` behind it."""
    radius = b.radius if powered else b.caster_radius
    swivel, wheel = f"{name}_swivel", f"{name}_wheel"
    parts = [link(f"{swivel}_link", inertial(b.caster_mass, 0.005, 0.005, 0.005, f"{-b.caster_offset / 2!r} 0 0")),
             joint(f"{swivel}_joint", "continuous", "base_link", f"{swivel}_link", f"{x!r} {y!r} {radius + 0.05!r}",
                   axis="0 0 1"),
             link(f"{wheel}_link", cylinder_inertial(b.wheel_mass, radius, 0.03, "y"),
                  cylinder(radius, 0.03, f"{HALF_PI!r} 0 0")),
             joint(f"{wheel}_joint", "continuous", f"{swivel}_link", f"{wheel}_link",
                   f"{-b.caster_offset!r} 0 -0.05")]  # fmt: skip
    if powered:
        parts += [transmission(f"{swivel}_joint"), transmission(f"{wheel}_joint")]
    return "".join(parts)


def offset_caster_urdf(b: Base = Base(caster_offset=0.03), powered: bool = False) -> str:
    """Off-centred casters (module docstring): passive ones front and rear of a differential drive, or four
    powered ones at the corners of :meth:`Base.wheel_centres` (``powered``)."""
    parts = [body(b)]
    if powered:
        for corner, (x, y, _) in b.wheel_centres().items():
            parts.append(_caster(b, f"caster_{corner}", x, y, powered=True))
    else:
        for side, sy in (("left", 1), ("right", -1)):
            parts.append(_fixed_wheel(b, f"wheel_{side}", "base_link", (b.x_offset, sy * b.track / 2, b.radius)))
            parts.append(transmission(f"wheel_{side}_joint"))
        for name, sx in (("caster_front", 1), ("caster_rear", -1)):
            parts.append(_caster(b, name, b.x_offset + sx * b.wheelbase / 2, 0.0, powered=False))
    if b.arm:
        parts.append(arm("base_link", f"0 0 {b.body_com_z + 0.1!r}"))
    return robot("offset_casters_powered" if powered else "offset_casters", *parts)


BALL = 0.03
"""[m] the turntable's ball casters' radius."""
BALL_AHEAD = (0.15, 0.055)
"""[m] the turntable's ball casters at (x, +-y) on the turntable (HSR's: 0.1495, +-0.055)."""


def turntable_urdf(b: Base = Base(radius=0.04, track=0.266, caster_offset=0.11, arm=False)) -> str:
    """The turntable base (module docstring): the wheels at (-caster_offset, +-track / 2), the balls at
    (:data:`BALL_AHEAD`) on the turntable, every contact on z = 0 at the turntable's angle 0."""
    parts = [body(b),
             link("turntable_link", inertial(b.caster_mass, 0.05, 0.05, 0.1)),
             joint("turntable_joint", "continuous", "base_link", "turntable_link", "0 0 0", axis="0 0 1"),
             transmission("turntable_joint")]  # fmt: skip
    for side, sy in (("left", 1), ("right", -1)):
        parts.append(_fixed_wheel(b, f"wheel_{side}", "turntable_link", (-b.caster_offset, sy * b.track / 2, b.radius)))
        parts.append(transmission(f"wheel_{side}_joint"))
        ball = f"ball_{side}"
        parent = "turntable_link"
        xyz = f"{BALL_AHEAD[0]!r} {sy * BALL_AHEAD[1]!r} {BALL!r}"
        for axis, name in (("1 0 0", "x"), ("0 1 0", "y"), ("0 0 1", "z")):
            child = f"{ball}_{name}_link"
            sphere = f'<geometry><sphere radius="{BALL!r}"/></geometry>' if name == "z" else None
            parts += [link(child, inertial(0.1, 1e-4, 1e-4, 1e-4), sphere),
                      joint(f"{ball}_{name}_joint", "continuous", parent, child, xyz, axis=axis)]  # fmt: skip
            parent, xyz = child, "0 0 0"
    if b.arm:
        parts.append(arm("base_link", f"0 0 {b.body_com_z + 0.1!r}"))
    return robot("turntable", *parts)


STEER_LIMIT = 0.6
"""The car's steering joints' range +-[rad]."""


def car_urdf(b: Base = Base(arm=False)) -> str:
    """A car (module docstring): driven rear wheels, front wheels on ``revolute`` steering joints about z."""
    parts = [body(b)]
    for corner, (x, y, z) in b.wheel_centres().items():
        if corner.startswith("rear"):
            parts.append(_fixed_wheel(b, f"wheel_{corner}", "base_link", (x, y, z)))
            parts.append(transmission(f"wheel_{corner}_joint"))
            continue
        steer = f"steer_{corner}"
        parts.append(link(f"{steer}_link", inertial(0.5, 0.001, 0.001, 0.001)))
        parts.append(joint(f"{steer}_joint", "revolute", "base_link", f"{steer}_link", f"{x!r} {y!r} {z!r}",
                           axis="0 0 1", limit=f'<limit lower="{-STEER_LIMIT}" upper="{STEER_LIMIT}" effort="20" '
                           'velocity="2"/>'))  # fmt: skip
        parts.append(transmission(f"{steer}_joint"))
        parts.append(_fixed_wheel(b, f"wheel_{corner}", f"{steer}_link", (0.0, 0.0, 0.0)))
    if b.arm:
        parts.append(arm("base_link", f"0 0 {b.body_com_z + 0.1!r}"))
    return robot("car", *parts)


SHIPPED = {"skid_steer_arm.urdf": skid_steer_urdf, "pr2_like_casters.urdf": caster_pr2_urdf}
"""The bases the examples load from urdf/ (a test keeps the files equal to these functions' text)."""


def main() -> None:
    """Write :data:`SHIPPED` into the repository's urdf/ folder."""
    from pathlib import Path

    folder = Path(__file__).resolve().parents[2] / "urdf"
    for name, build in SHIPPED.items():
        (folder / name).write_text(build())


if __name__ == "__main__":
    main()
