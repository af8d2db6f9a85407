"""Read a URDF's kinematic tree with the standard library, and check it before Pinocchio sees it.

Only what mobman needs is read: links with their collision and visual
geometry (cylinder, sphere, box, mesh), joints with their type, parent,
child, origin, axis and limits. The checks give one-line errors naming the
file and the element (urdfdom would print C++ lines first): a document that
is not XML or not a ``<robot>``, an element without its name, a joint whose
parent or child link does not exist, a link with two parent joints, a joint
loop, no or several root links, and inertial values Pinocchio would take as
given (a non-finite origin, mass or moment; a negative mass, ixx, iyy or
izz).

Reading with ``xml.etree`` costs about a millisecond for TIAGo, where
yourdfpy would import trimesh (about 1 s).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

from mobman.errors import RobotError

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


@dataclass(frozen=True)
class Geometry:
    """One collision or visual shape of a link.

    Attributes:
        kind: "cylinder", "sphere", "box", "mesh" (or "unknown").
        origin: (4, 4) placement of the shape in its link's frame [m].
        radius: cylinder or sphere radius [m] (else None).
        length: cylinder length [m] (else None).
        filename: the mesh's file name as written (else None).
        scale: the mesh's scale factors (x, y, z).
        size: a box's edge lengths along its x, y, z [m] (else None).
    """

    kind: str
    origin: NDArray[np.float64]
    radius: float | None = None
    length: float | None = None
    filename: str | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    size: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class Link:
    name: str
    collisions: tuple[Geometry, ...]
    visuals: tuple[Geometry, ...]


@dataclass(frozen=True)
class Joint:
    """A URDF joint: origin (4, 4) of the child link in the parent link [m]; axis (3,) in the child frame.

    lower, upper: position limits [rad or m] (None when the URDF gives none).
    mimic: (leader joint, multiplier, offset) of a ``<mimic>`` element: this joint's position is
        multiplier * leader + offset [rad or m]; None without one.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: NDArray[np.float64]
    axis: NDArray[np.float64]
    lower: float | None
    upper: float | None
    mimic: tuple[str, float, float] | None = None


@dataclass(frozen=True)
class UrdfTree:
    """The links and joints of a URDF, in file order, with its root link.

    transmitted: the joints that a ``<transmission>`` names (actuated, as ROS control sees them).
    reductions: (joint, n) for each simple transmission (one joint, one actuator) whose ``<mechanicalReduction>``
        n is not 1: the motor turns n times the joint and delivers 1/n of its effort (ROS transmission_interface).
    coupled: the joints of transmissions with more than one joint or actuator (PR2's wrist differential), whose
        motor efforts mix several joints' efforts.
    """

    name: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    root: str
    transmitted: tuple[str, ...] = ()
    reductions: tuple[tuple[str, float], ...] = ()
    coupled: tuple[str, ...] = ()

    def link(self, name: str) -> Link:
        return next(link for link in self.links if link.name == name)

    def joint(self, name: str) -> Joint | None:
        return next((j for j in self.joints if j.name == name), None)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
"""A decimal number as urdfdom reads one (Python's float() also takes "4_0", "inf", "nan" and padding)."""


def _floats(text: str | None, n: int, what: str, source: str, default: tuple[float, ...]) -> tuple[float, ...]:
    """``n`` finite numbers separated by spaces; a single number may be indented but not followed by spaces
    (urdfdom reads mass="4 " as no mass at all, silently)."""
    if text is None:
        return default
    tokens = text.split() if n > 1 else [text.lstrip()]
    values = tuple(float(v) for v in tokens if NUMBER.fullmatch(v))
    if len(values) != len(tokens) or len(values) != n or not all(math.isfinite(v) for v in values):
        expected = "a finite number" if n == 1 else f"{n} finite numbers"
        raise RobotError(f"{source}: {what} must be {expected}, got {text!r}")
    return values


def _origin(element: ET.Element | None, what: str, source: str) -> NDArray[np.float64]:
    out = np.eye(4)
    if element is not None:
        xyz = _floats(element.get("xyz"), 3, f"{what} origin xyz", source, (0.0, 0.0, 0.0))
        rpy = _floats(element.get("rpy"), 3, f"{what} origin rpy", source, (0.0, 0.0, 0.0))
        out[:3, :3] = rpy_matrix(*rpy)
        out[:3, 3] = xyz
    return out


def _number(element: ET.Element, key: str, what: str, source: str) -> float | None:
    text = element.get(key)
    return None if text is None else _floats(text, 1, f"{what} {key}", source, ())[0]


def _size(element: ET.Element, key: str, what: str, source: str) -> float | None:
    """A shape's radius or length [m]: a number >= 0 (a negative one would move the shape's lowest point)."""
    value = _number(element, key, what, source)
    if value is not None and value < 0.0:
        raise RobotError(f"{source}: {what} {key} must be >= 0 [m], got {element.get(key)!r}")
    return value


def _geometry(element: ET.Element, what: str, source: str) -> Geometry:
    origin = _origin(element.find("origin"), what, source)
    shape = element.find("geometry")
    first = None if shape is None else next(iter(shape), None)
    if first is None:
        return Geometry("unknown", origin)
    if first.tag == "cylinder":
        return Geometry("cylinder", origin, _size(first, "radius", what, source), _size(first, "length", what, source))
    if first.tag == "sphere":
        return Geometry("sphere", origin, _size(first, "radius", what, source))
    if first.tag == "mesh":
        scale = _floats(first.get("scale"), 3, f"{what} mesh scale", source, (1.0, 1.0, 1.0))
        return Geometry("mesh", origin, filename=first.get("filename"), scale=(scale[0], scale[1], scale[2]))
    if first.tag == "box":
        size = _floats(first.get("size"), 3, f"{what} box size", source, (0.0, 0.0, 0.0))
        return Geometry("box", origin, size=(size[0], size[1], size[2]))
    return Geometry("unknown", origin)


MOMENT_RTOL, MOMENT_ATOL = 1e-9, 1e-12  # [-, kg m^2] a diagonal moment may be this far below zero (rounding)


def _check_inertial(element: ET.Element | None, link: str, source: str) -> None:
    """A link's <inertial>: a finite origin, a finite mass >= 0, finite moments with ixx, iyy, izz >= 0.

    Tensors that are not positive semi-definite are accepted: CAD exports have them (TIAGo's antenna
    links, with eigenvalues of -3.5e-8 kg m^2), and Pinocchio takes them as given.
    """
    if element is None:
        return
    what = f"link {link!r} inertial"
    _origin(element.find("origin"), what, source)
    mass = element.find("mass")
    value = None if mass is None else _number(mass, "value", f"{what} mass", source)
    if value is not None and value < 0:
        raise RobotError(f"{source}: {what} mass is negative: {value} kg")
    inertia = element.find("inertia")
    if inertia is None:
        return
    moments = {
        key: _number(inertia, key, f"{what} inertia", source) for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    }
    principal = [(key, moments[key] or 0.0) for key in ("ixx", "iyy", "izz")]
    largest = max(abs(value) for _, value in principal)
    for key, value in principal:
        if value < -(MOMENT_RTOL * largest + MOMENT_ATOL):  # a CAD export's -1e-19 is rounding
            raise RobotError(f"{source}: {what} has a negative moment of inertia: {key}={value} kg m^2")


def _name(element: ET.Element, what: str, source: str) -> str:
    name = element.get("name")
    if not name:
        raise RobotError(f"{source}: a <{what}> element lacks its 'name' attribute")
    return name


def _mimic(element: ET.Element, name: str, source: str) -> tuple[str, float, float] | None:
    """(leader, multiplier, offset) of a joint's ``<mimic>`` (URDF defaults: multiplier 1, offset 0), or None."""
    mimic = element.find("mimic")
    if mimic is None:
        return None
    leader = mimic.get("joint")
    if not leader:
        raise RobotError(f"{source}: joint {name!r} has a <mimic> without its joint=...")
    what = f"joint {name!r} mimic"
    multiplier = _number(mimic, "multiplier", what, source)
    offset = _number(mimic, "offset", what, source)
    return leader, 1.0 if multiplier is None else multiplier, 0.0 if offset is None else offset


def parse_tree(text: str, source: str) -> UrdfTree:
    """Parse and check the URDF ``text`` (``source`` names it in errors)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RobotError(f"{source} does not parse as URDF: not well-formed XML ({exc})") from exc
    if root.tag != "robot":
        raise RobotError(f"{source} does not parse as URDF: its top element is <{root.tag}>, not <robot>")
    robot_name = _name(root, "robot", source)
    links: list[Link] = []
    for element in root.findall("link"):
        name = _name(element, "link", source)
        if any(link.name == name for link in links):
            raise RobotError(f"{source}: link {name!r} is defined twice")
        collisions = tuple(_geometry(g, f"link {name!r} collision", source) for g in element.findall("collision"))
        visuals = tuple(_geometry(g, f"link {name!r} visual", source) for g in element.findall("visual"))
        _check_inertial(element.find("inertial"), name, source)
        links.append(Link(name, collisions, visuals))
    if not links:
        raise RobotError(f"{source} does not parse as URDF: it has no <link>")
    names = {link.name for link in links}
    joints: list[Joint] = []
    parent_of: dict[str, str] = {}
    for element in root.findall("joint"):
        name = _name(element, "joint", source)
        if any(j.name == name for j in joints):
            raise RobotError(f"{source}: joint {name!r} is defined twice")
        kind = element.get("type")
        if kind not in JOINT_TYPES:
            raise RobotError(f"{source}: joint {name!r} has type {kind!r}; URDF types are {', '.join(JOINT_TYPES)}")
        ends = []
        for tag in ("parent", "child"):
            end = element.find(tag)
            link = None if end is None else end.get("link")
            if link is None:
                raise RobotError(f"{source}: joint {name!r} lacks its <{tag} link=...>")
            if link not in names:
                raise RobotError(f"{source}: joint {name!r} names {tag} link {link!r}, which is not defined")
            ends.append(link)
        parent, child = ends
        if child in parent_of:
            raise RobotError(
                f"{source}: link {child!r} has two parent joints, {parent_of[child]!r} and {name!r}; "
                "a URDF must be a tree"
            )
        parent_of[child] = name
        axis_element = element.find("axis")
        axis = np.array(_floats(None if axis_element is None else axis_element.get("xyz"), 3,
                                f"joint {name!r} axis", source, (1.0, 0.0, 0.0)))  # fmt: skip
        if kind in ("revolute", "continuous", "prismatic"):
            norm = float(np.linalg.norm(axis))
            if not norm > 0:
                raise RobotError(f"{source}: joint {name!r} has a zero axis")
            axis = axis / norm
        limit = element.find("limit")
        lower = None if limit is None else _number(limit, "lower", f"joint {name!r} limit", source)
        upper = None if limit is None else _number(limit, "upper", f"joint {name!r} limit", source)
        origin = _origin(element.find("origin"), f"joint {name!r}", source)
        joints.append(Joint(name, kind, parent, child, origin, axis, lower, upper, _mimic(element, name, source)))
    roots = [link.name for link in links if link.name not in parent_of]
    by_child = {j.child: j for j in joints}
    for link in names:  # walking up from every link must end at a root, not in a loop
        seen, at = {link}, link
        while at in by_child:
            at = by_child[at].parent
            if at in seen:
                loop = [j.name for j in joints if j.child in seen]
                raise RobotError(f"{source}: the joints {', '.join(loop)} form a loop; a URDF must be a tree")
            seen.add(at)
    if len(roots) != 1:
        raise RobotError(f"{source}: {len(roots)} links have no parent joint ({', '.join(roots)}); a URDF has one root")
    transmitted = tuple(
        actuated for element in root.iter("transmission") for j in element.findall("joint")
        if (actuated := j.get("name"))
    )
    reductions, coupled = _reductions(root)
    return UrdfTree(robot_name, tuple(links), tuple(joints), roots[0], transmitted, reductions, coupled)


def _reductions(root: ET.Element) -> tuple[tuple[tuple[str, float], ...], tuple[str, ...]]:
    """:attr:`UrdfTree.reductions` and :attr:`UrdfTree.coupled` of a URDF's ``<transmission>`` elements (the
    ``<mechanicalReduction>`` under ``<actuator>``, or directly under ``<transmission>`` in the older format);
    a reduction that is not a finite non-zero number is left out (the efforts are joint-side either way)."""
    reductions: dict[str, float] = {}
    coupled: dict[str, None] = {}
    for element in root.iter("transmission"):
        joints = [name for j in element.findall("joint") if (name := j.get("name"))]
        if len(joints) > 1 or len(element.findall("actuator")) > 1:
            coupled.update(dict.fromkeys(joints))
            continue
        found = element.find(".//mechanicalReduction")
        if not joints or found is None or found.text is None:
            continue
        try:
            n = float(found.text)
        except ValueError:
            continue
        if math.isfinite(n) and n != 0.0 and n != 1.0:
            reductions[joints[0]] = n
    return tuple(reductions.items()), tuple(coupled)


def link_placements(tree: UrdfTree) -> dict[str, NDArray[np.float64]]:
    """Every link's (4, 4) placement in the root link's frame with all joints at 0 [m]."""
    by_child = {j.child: j for j in tree.joints}
    out: dict[str, NDArray[np.float64]] = {tree.root: np.eye(4)}

    for link in tree.links:
        chain = []
        at = link.name
        while at not in out:  # walk up to a placed link, then place the chain down from it
            chain.append(by_child[at])
            at = by_child[at].parent
        for joint in reversed(chain):
            out[joint.child] = out[joint.parent] @ joint.origin
    return out


def ancestors(tree: UrdfTree, name: str) -> list[Joint]:
    """The joints between joint ``name`` and the root, nearest first (not ``name`` itself)."""
    by_child = {j.child: j for j in tree.joints}
    joint = tree.joint(name)
    out = []
    while joint is not None and joint.parent in by_child:
        joint = by_child[joint.parent]
        out.append(joint)
    return out


def with_reference_link(text: str, root: str, shift: float, link: str, joint: str) -> str:
    """The URDF with a new root link ``link`` whose frame is ``shift`` [m] ahead of ``root``'s along its x axis.

    ``root`` hangs from the new link by the fixed joint ``joint`` at x = -shift;
    Pinocchio merges the two into one body, so the planar root joint then
    carries the new frame.
    """
    closing = list(re.finditer(r"</robot\s*>", text))
    if not closing:
        raise RobotError(f"the URDF has no closing </robot> tag to add the reference link {link!r} before")
    end = closing[-1].start()
    addition = (
        f"  <link name={quoteattr(link)}/>\n"
        f'  <joint name={quoteattr(joint)} type="fixed">\n'
        f"    <parent link={quoteattr(link)}/>\n"
        f"    <child link={quoteattr(root)}/>\n"
        f'    <origin xyz="{float(-shift)!r} 0 0" rpy="0 0 0"/>\n'
        "  </joint>\n"
    )
    return text[:end] + addition + text[end:]


def with_joint_origin(text: str, joint: str, xyz: tuple[float, float, float]) -> str:
    """The URDF with joint ``joint``'s origin at ``xyz`` [m] in its parent link (its rpy kept)."""
    opening = re.compile(r"<joint\b[^>]*\bname\s*=\s*([\"'])" + re.escape(joint) + r"\1[^>]*>")
    start = opening.search(text)
    if start is None:
        raise RobotError(f"the URDF has no joint {joint!r} to move")
    end = text.find("</joint>", start.end())
    body = text[start.end() : end]
    value = " ".join(repr(float(v)) for v in xyz)
    origin = re.search(r"<origin\b[^>]*?/?>", body)
    if origin is None:
        body = f'<origin xyz="{value}"/>' + body
    elif re.search(r"\bxyz\s*=", origin.group(0)):
        tag = re.sub(r"\bxyz\s*=\s*([\"'])[^\"']*\1", f'xyz="{value}"', origin.group(0), count=1)
        body = body[: origin.start()] + tag + body[origin.end() :]
    else:
        body = (
            body[: origin.start()]
            + origin.group(0).replace("<origin", f'<origin xyz="{value}"', 1)
            + body[origin.end() :]
        )
    return text[: start.end()] + body + text[end:]
