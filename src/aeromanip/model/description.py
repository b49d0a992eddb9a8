"""Model description read from URDF, with validation that names the offending link or joint.

URDF is parsed by ``urdf_parser_py`` (the parser adam-robotics uses, so both read the file the
same way). The description is validated before any symbolic work, then re-serialized with unit
joint axes; that normalized URDF is what the dynamics are built from. Geometry is ignored.
"""

from __future__ import annotations

import io
import contextlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import urdf_parser_py.urdf as urdf
from urdf_parser_py.xml_reflection.core import ParseError

# Prismatic joints are rejected: adam-robotics 0.5's CRBA fails on them (matrix size mismatch).
SUPPORTED_JOINTS = ("revolute", "continuous", "fixed")


class ModelError(ValueError):
    """A model file or description is invalid; the message names the file and the element."""


@dataclass(frozen=True)
class Body:
    """A rigid body: mass (kg), CoM (m) and 3x3 inertia about the CoM (kg m^2), in its own frame."""

    name: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Joint:
    """A joint: type, parent and child link, origin (4x4 pose in the parent frame) and unit axis."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray


@dataclass(frozen=True)
class ModelDescription:
    """A validated kinematic tree: the base link, bodies, joints (file order) and the source."""

    name: str
    base: str
    bodies: dict[str, Body]
    joints: list[Joint]
    source: str
    urdf_text: str = field(repr=False)

    @property
    def moving_joints(self) -> list[Joint]:
        """Joints with a coordinate, in file order: the order of r."""
        return [j for j in self.joints if j.type != "fixed"]

    @property
    def total_mass(self) -> float:
        return float(sum(b.mass for b in self.bodies.values()))


def _rpy_matrix(rpy) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _pose(origin) -> np.ndarray:
    T = np.eye(4)
    if origin is not None:
        T[:3, :3] = _rpy_matrix(origin.rpy or (0, 0, 0))
        T[:3, 3] = origin.xyz or (0, 0, 0)
    return T


def _check_inertia(where: str, inertia: np.ndarray) -> None:
    if not np.all(np.isfinite(inertia)):
        raise ModelError(f"{where}: inertia has non-finite entries")
    if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-12 * max(1.0, np.abs(inertia).max())):
        raise ModelError(f"{where}: inertia is not symmetric")
    eig = np.linalg.eigvalsh(inertia)
    if eig[0] <= 0:
        raise ModelError(
            f"{where}: inertia is not positive definite (principal moments {np.array2string(eig, precision=4)} kg m^2)"
        )
    tol = 1e-9 * eig[-1]
    if eig[0] + eig[1] < eig[2] - tol:
        raise ModelError(
            f"{where}: principal moments {np.array2string(eig, precision=4)} kg m^2 break the triangle "
            f"inequality I1 + I2 >= I3: no physical body has this inertia"
        )


def _parse(text: str, source: str) -> urdf.URDF:
    try:
        ET.fromstring(text)
    except ET.ParseError as e:
        raise ModelError(f"{source}: not well-formed XML: {e}") from None
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            return urdf.URDF.from_xml_string(text)
    except (ParseError, ValueError, KeyError, TypeError, AttributeError, AssertionError) as e:
        msg = str(e).replace("\n", " ")
        raise ModelError(f"{source}: invalid URDF: {msg}") from None


def _rpy_of(R: np.ndarray) -> list[float]:
    """URDF roll-pitch-yaw of a rotation matrix (inverse of :func:`_rpy_matrix`)."""
    pitch = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    if abs(R[2, 0]) < 1 - 1e-12:
        return [float(np.arctan2(R[2, 1], R[2, 2])), pitch, float(np.arctan2(R[1, 0], R[0, 0]))]
    return [0.0, pitch, float(np.arctan2(-R[0, 1], R[1, 1]))]


def _reroot(robot, base_link: str, parent_of: dict, source: str) -> None:
    """Make ``base_link`` the root by reversing the fixed joints between it and the root.

    Only fixed joints can be reversed (their inverse is again a fixed joint); ``parent_of`` is
    updated in place.
    """
    joints = {j.name: j for j in robot.joints}
    path, link, seen = [], base_link, {base_link}
    while link in parent_of:
        j = joints[parent_of[link]]
        if j.type != "fixed":
            raise ModelError(
                f"{source}: base_link '{base_link}' is not the root of the tree, and joint '{j.name}' ({j.type}) "
                "between it and the root moves; only fixed joints can be reversed to make it the root"
            )
        path.append(j)
        link = j.parent
        if link in seen:
            raise ModelError(f"{source}: the joints form a cycle through link '{link}'")
        seen.add(link)
    for j in path:
        T = np.linalg.inv(_pose(j.origin))
        j.origin = urdf.Pose(xyz=T[:3, 3].tolist(), rpy=_rpy_of(T[:3, :3]))
        del parent_of[j.child]
        j.parent, j.child = j.child, j.parent
    for j in path:
        parent_of[j.child] = j.name


def _duplicates(names) -> list[str]:
    seen, dup = set(), []
    for n in names:
        if n in seen and n not in dup:
            dup.append(n)
        seen.add(n)
    return dup


def describe_urdf(text: str, source: str = "<string>", base_link: str | None = None) -> ModelDescription:
    """Parse and validate URDF text; raise :class:`ModelError` naming the element at fault."""
    robot = _parse(text, source)
    link_names = [l.name for l in robot.links]
    joint_names = [j.name for j in robot.joints]
    if not link_names:
        raise ModelError(f"{source}: the robot has no links")
    for kind, names in (("link", link_names), ("joint", joint_names)):
        dup = _duplicates(names)
        if dup:
            raise ModelError(f"{source}: duplicate {kind} name '{dup[0]}'")

    links = set(link_names)
    parent_of: dict[str, str] = {}
    for j in robot.joints:
        for role, ln in (("parent", j.parent), ("child", j.child)):
            if ln not in links:
                raise ModelError(f"{source}: joint '{j.name}': unknown {role} link '{ln}'")
        if j.type not in SUPPORTED_JOINTS:
            raise ModelError(
                f"{source}: joint '{j.name}': type '{j.type}' is not supported "
                f"(supported: {', '.join(SUPPORTED_JOINTS)}; the base is always free-flying)"
            )
        if j.mimic is not None:
            raise ModelError(f"{source}: joint '{j.name}': mimic joints are not supported")
        if j.child in parent_of:
            raise ModelError(
                f"{source}: link '{j.child}' has two parent joints ('{parent_of[j.child]}' and '{j.name}'): "
                "the joints must form a tree"
            )
        parent_of[j.child] = j.name

    if base_link is not None:
        if base_link not in links:
            raise ModelError(f"{source}: base_link '{base_link}' is not a link of the model")
        if base_link in parent_of:
            _reroot(robot, base_link, parent_of, source)
    roots = [l for l in link_names if l not in parent_of]
    if not roots:
        raise ModelError(f"{source}: the joints form a cycle: every link has a parent")
    children: dict[str, list] = {l: [] for l in link_names}
    for j in robot.joints:
        children[j.parent].append(j)
    base = base_link or roots[0]
    reached, stack = {base}, [base]
    while stack:
        for j in children[stack.pop()]:
            if j.child not in reached:
                reached.add(j.child)
                stack.append(j.child)
    unreached = [l for l in link_names if l not in reached]
    if unreached:
        if len(roots) > 1:
            raise ModelError(
                f"{source}: the tree has several roots ({', '.join(repr(r) for r in roots)}); "
                "connect them by joints or choose base_link"
            )
        raise ModelError(f"{source}: the joints form a cycle through links {', '.join(repr(l) for l in unreached)}")

    bodies: dict[str, Body] = {}
    for l in robot.links:
        where = f"{source}: link '{l.name}'"
        if l.inertial is None:
            bodies[l.name] = Body(l.name, 0.0, np.zeros(3), np.zeros((3, 3)))
            continue
        mass = float(l.inertial.mass if l.inertial.mass is not None else 0.0)
        if not np.isfinite(mass) or mass <= 0:
            raise ModelError(
                f"{where}: mass must be positive (got {mass} kg); remove <inertial> for a massless frame"
            )
        if l.inertial.inertia is None:
            raise ModelError(f"{where}: <inertial> has no <inertia>")
        if l.inertial.origin is None:  # URDF's default; adam needs it spelled out
            l.inertial.origin = urdf.Pose(xyz=[0.0, 0.0, 0.0], rpy=[0.0, 0.0, 0.0])
        T = _pose(l.inertial.origin)
        I_local = np.array(l.inertial.inertia.to_matrix(), float)
        _check_inertia(where, I_local)
        bodies[l.name] = Body(l.name, mass, T[:3, 3].copy(), T[:3, :3] @ I_local @ T[:3, :3].T)

    joints: list[Joint] = []
    for j in robot.joints:
        if j.origin is None:
            j.origin = urdf.Pose(xyz=[0.0, 0.0, 0.0], rpy=[0.0, 0.0, 0.0])
        axis = np.array(j.axis if j.axis is not None else (1.0, 0.0, 0.0), float)
        if j.type != "fixed":
            norm = np.linalg.norm(axis)
            if not np.isfinite(norm) or norm < 1e-12:
                raise ModelError(f"{source}: joint '{j.name}': axis {axis.tolist()} has zero length")
            axis = axis / norm
            j.axis = axis.tolist()
        joints.append(Joint(j.name, j.type, j.parent, j.child, _pose(j.origin), axis))

    def subtree_mass(link: str) -> float:
        return bodies[link].mass + sum(subtree_mass(c.child) for c in children[link])

    for j in joints:
        if j.type != "fixed" and subtree_mass(j.child) <= 0:
            raise ModelError(f"{source}: joint '{j.name}' moves no mass (link '{j.child}' and its children are massless)")
    if subtree_mass(base) <= 0:
        raise ModelError(f"{source}: the model has no mass")

    return ModelDescription(robot.name, base, bodies, joints, source, robot.to_xml_string())


def describe_file(path, base_link: str | None = None) -> ModelDescription:
    """Read and validate a URDF file (see :func:`describe_urdf`)."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ModelError(f"{path}: file not found") from None
    except OSError as e:
        raise ModelError(f"{path}: cannot read: {e.strerror}") from None
    return describe_urdf(text, str(path), base_link)
