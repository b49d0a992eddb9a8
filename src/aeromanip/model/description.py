"""Model description read from URDF, with validation that names the offending link or joint.

URDF is parsed by ``urdf_parser_py``. The description keeps every link and joint as written (the
link frames are the model's frames); :attr:`ModelDescription.tree` lumps the links behind fixed
joints into the body of their nearest moving ancestor, which is what the dynamics are built on.
Zero-mass links behind fixed joints are then just frames, and point masses are fine wherever the
mass matrix stays positive definite (:class:`aeromanip.model.Model` checks it). The links'
``<visual>`` geometry is kept for drawing only (:attr:`ModelDescription.visuals`); the dynamics
ignore it.
"""

from __future__ import annotations

import io
import contextlib
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path

import numpy as np
import urdf_parser_py.urdf as urdf
from urdf_parser_py.xml_reflection.core import ParseError

from aeromanip.errors import Error
from aeromanip.io import read_text as io_read_text

MOVING_JOINTS = ("revolute", "continuous", "prismatic")
SUPPORTED_JOINTS = (*MOVING_JOINTS, "fixed")


class ModelError(Error, ValueError):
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
    """A joint: type, parent and child link, origin (4x4 pose in the parent frame), unit axis, and
    what the description says of its limits and losses.

    ``lower``/``upper``: position limits (rad, or m for prismatic; infinite when absent or
    continuous); ``effort``: torque (N m) or force (N) limit, ``velocity``: rate limit (rad/s or
    m/s), infinite when absent; ``damping`` (N m s/rad) and ``friction`` (Coulomb, N m).
    """

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float = -math.inf
    upper: float = math.inf
    effort: float = math.inf
    velocity: float = math.inf
    damping: float = 0.0
    friction: float = 0.0


@dataclass(frozen=True)
class Visual:
    """One piece of a link's visual geometry, at ``pose`` (4x4) in the link frame; for drawing only.

    ``kind`` and ``size`` (m): ``"box"`` (full extents x, y, z), ``"cylinder"`` (radius, length
    along z, centred), ``"sphere"`` (radius,), ``"capsule"`` (radius, length between the cap
    centres, along z), ``"ellipsoid"`` (semi-axes x, y, z), or ``"mesh"``: the file ``mesh``
    (resolved; it may be missing) scaled by ``size`` per axis, or, from MJCF, MuJoCo's compiled
    ``vertices`` (m, in the visual's frame; ``size`` is then 1, 1, 1) with triangle ``faces``.
    ``rgba``: colour in 0..1, or None when not given.
    """

    link: str
    kind: str
    size: tuple[float, ...]
    pose: np.ndarray
    mesh: Path | None = None
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    rgba: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class Frame:
    """A link frame fixed to body ``body`` of a :class:`Tree`, at ``pose`` (4x4) in that body's frame."""

    name: str
    body: int
    pose: np.ndarray


@dataclass(frozen=True)
class Tree:
    """The kinematic tree with fixed joints lumped: what the rigid-body algorithms run on.

    ``bodies[0]`` is the base with everything fixed to it; ``bodies[k + 1]`` is the child of moving
    joint ``joints[k]`` (the order of r), whose origin is given in the frame of body
    ``parents[k]``. ``order`` lists the joints parents first; ``frames`` maps every link name to
    where it sits.
    """

    bodies: tuple[Body, ...]
    joints: tuple[Joint, ...]
    parents: tuple[int, ...]
    order: tuple[int, ...]
    frames: dict[str, Frame]

    @property
    def n(self) -> int:
        return len(self.joints)


def _lump(name: str, parts) -> Body:
    """One body from (mass, com, inertia) parts already expressed in its frame."""
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m if m > 0 else np.zeros(3)
    inertia = np.zeros((3, 3))
    for mk, ck, Ik in parts:
        d = ck - c
        inertia += Ik + mk * (d @ d * np.eye(3) - np.outer(d, d))
    return Body(name, float(m), c, inertia)


@dataclass(frozen=True)
class ModelDescription:
    """A validated kinematic tree: the base link, bodies and joints (file order), and the source.

    ``bodies`` and ``joints`` are the links and joints as described (every link a frame);
    ``tree`` is the lumped tree of the dynamics; ``visuals`` the links' visual geometry; ``notes``
    what the reader read otherwise than written or left out (one line each).
    """

    name: str
    base: str
    bodies: dict[str, Body]
    joints: list[Joint]
    source: str
    visuals: tuple[Visual, ...] = ()
    #: one-line remarks on what the reader read differently from the letter of the file or left out
    notes: tuple[str, ...] = ()

    @property
    def moving_joints(self) -> list[Joint]:
        """Joints with a coordinate, in file order: the order of r."""
        return [j for j in self.joints if j.type != "fixed"]

    @property
    def total_mass(self) -> float:
        return float(sum(b.mass for b in self.bodies.values()))

    @cached_property
    def tree(self) -> Tree:
        children: dict[str, list[Joint]] = {}
        for j in self.joints:
            children.setdefault(j.parent, []).append(j)
        moving = {j.name: k for k, j in enumerate(self.moving_joints)}
        where = {self.base: (0, np.eye(4))}  # link -> (body index, pose in that body)
        parents, joints, order = [0] * len(moving), [None] * len(moving), []
        stack = [self.base]
        while stack:
            link = stack.pop()
            body, T = where[link]
            for j in reversed(children.get(link, [])):
                if j.type == "fixed":
                    where[j.child] = (body, T @ j.origin)
                else:
                    k = moving[j.name]
                    parents[k] = body
                    order.append(k)
                    joints[k] = replace(j, origin=T @ j.origin)
                    where[j.child] = (k + 1, np.eye(4))
                stack.append(j.child)
        parts = [[] for _ in range(len(moving) + 1)]
        for link, b in self.bodies.items():
            body, T = where[link]
            R = T[:3, :3]
            parts[body].append((b.mass, R @ b.com + T[:3, 3], R @ b.inertia @ R.T))
        names = [self.base] + [j.child for j in self.moving_joints]
        bodies = tuple(_lump(names[i], parts[i]) for i in range(len(parts)))
        frames = {link: Frame(link, body, T) for link, (body, T) in where.items()}
        return Tree(bodies, tuple(joints), tuple(parents), tuple(order), frames)


def _rpy_matrix(rpy) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll), from the angles as written
    (rad; 1.5708 is 1.5708, not pi/2, as Pinocchio, MuJoCo and ROS read it)."""
    # a non-finite angle gives NaN entries, which the callers' finiteness checks name
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(a), math.sin(a)) if math.isfinite(a) else (math.nan,) * 2
                                    for a in map(float, rpy))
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


def values(a) -> str:
    """Numbers on one line, 4 significant digits: "1e-04, 1e-04, 0.001" (messages stay one line)."""
    return ", ".join(f"{float(x):.4g}" for x in np.ravel(a))


def _check_inertia(where: str, inertia: np.ndarray) -> None:
    """Finite, symmetric and positive semi-definite (a body's physical inertia is checked on the
    lumped bodies, :func:`_unphysical`)."""
    if not np.all(np.isfinite(inertia)):
        raise ModelError(f"{where}: inertia has non-finite entries")
    scale = max(np.abs(inertia).max(), 1e-300)
    if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-12 * scale):
        raise ModelError(f"{where}: inertia is not symmetric")
    eig = np.linalg.eigvalsh(inertia)
    if eig[0] < -1e-9 * eig[-1]:
        raise ModelError(f"{where}: inertia is not positive semi-definite (principal moments {values(eig)} kg m^2)")


def _unphysical(inertia: np.ndarray) -> np.ndarray | None:
    """The principal moments (kg m^2) if they break the triangle inequality I1 + I2 >= I3, which
    every rigid body obeys; None otherwise."""
    eig = np.linalg.eigvalsh(inertia)
    return eig if eig[0] + eig[1] < eig[2] - 1e-9 * eig[2] else None


def _check_lumped(description: "ModelDescription", balance: bool) -> "ModelDescription":
    """Each body of the lumped tree must have a physical inertia; a link that breaks the triangle
    inequality is fine when the body it is lumped into does not. With ``balance`` (MuJoCo's
    ``balanceinertia``) the principal moments of each such link of an unphysical body are set to
    their mean, with a note; otherwise ModelError naming the link and the option."""
    tree, source = description.tree, description.source
    bodies, notes = dict(description.bodies), list(description.notes)
    for k, lumped in enumerate(tree.bodies):
        if lumped.mass == 0 or _unphysical(lumped.inertia) is None:
            for n, f in tree.frames.items():
                eig = _unphysical(bodies[n].inertia) if f.body == k else None
                if eig is not None:
                    notes.append(f"{source}: link '{n}': principal moments {values(eig)} kg m^2 break the triangle "
                                 f"inequality; taken as written, since body '{lumped.name}' it is lumped into is physical")
            continue
        links = [n for n, f in tree.frames.items() if f.body == k and _unphysical(bodies[n].inertia) is not None]
        for n in links or [lumped.name]:
            eig = np.linalg.eigvalsh(bodies[n].inertia)
            if not balance:
                body = "" if n == lumped.name else f" (lumped into body '{lumped.name}', which breaks it too)"
                raise ModelError(
                    f"{source}: link '{n}'{body}: principal moments {values(eig)} kg m^2 break the triangle inequality "
                    "I1 + I2 >= I3: no physical body has this inertia; fix the file, or load with balance_inertia=True "
                    "(as MuJoCo's balanceinertia: the three moments set to their mean)")
            b = bodies[n]
            bodies[n] = Body(n, b.mass, b.com, np.trace(b.inertia) / 3 * np.eye(3))
            notes.append(f"{source}: link '{n}': principal moments {values(eig)} kg m^2 break the triangle inequality; "
                         f"set to their mean {np.trace(b.inertia) / 3:.4g} kg m^2 (balance_inertia)")
    return replace(description, bodies=bodies, notes=tuple(notes))


def root_tag(text: str, source: str) -> str:
    """The root element's tag of XML text; ModelError if the text is not well-formed XML."""
    try:
        return ET.fromstring(text).tag
    except ET.ParseError as e:
        raise ModelError(f"{source}: not well-formed XML: {e}") from None


def _parse(text: str, source: str) -> urdf.URDF:
    if root_tag(text, source) == "mujoco":
        raise ModelError(f"{source}: this is an MJCF (MuJoCo) file; use load_mjcf or load_model")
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
    """Make ``base_link`` the root: reverse the fixed joints between it and the root, or drop a
    virtual chain above it.

    A fixed joint's inverse is again a fixed joint. A chain with moving joints can be dropped when
    it is only a world attachment (massless links, nothing else hanging off them: prismatic x, y,
    z and yaw joints up to the vehicle, as some simulators export), since the base is free-flying.
    ``parent_of`` is updated in place.
    """
    joints = {j.name: j for j in robot.joints}
    path, link, seen = [], base_link, {base_link}
    while link in parent_of:
        j = joints[parent_of[link]]
        path.append(j)
        link = j.parent
        if link in seen:
            raise ModelError(f"{source}: the joints form a cycle through link '{link}'")
        seen.add(link)
    moving = [j for j in path if j.type != "fixed"]
    if moving:
        links = {l.name: l for l in robot.links}
        above = [j.parent for j in path]
        virtual = all(_massless(links[a]) and sum(k.parent == a for k in robot.joints) == 1 for a in above)
        if not virtual:
            raise ModelError(
                f"{source}: base_link '{base_link}' is not the root of the tree, and joint '{moving[0].name}' "
                f"({moving[0].type}) between it and the root moves; only fixed joints, or a chain of massless links "
                "with nothing else attached, can stand between the root and the base"
            )
        for j in path:
            robot.joints.remove(j)
            del parent_of[j.child]
        for a in above:
            robot.links.remove(links[a])
        return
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


def _massless(link) -> bool:
    return link.inertial is None or not (link.inertial.mass or 0.0)


def _drop_world(robot, source: str) -> str | None:
    """Remove a massless root on a ``floating`` joint to the vehicle (the base is always
    free-flying); return the vehicle's link when a massless ``world`` root holds it by a fixed
    joint instead (it becomes the base, the world a frame on it)."""
    links = {l.name: l for l in robot.links}
    has_parent = {j.child for j in robot.joints}
    for j in [j for j in robot.joints if j.type == "floating"]:
        root = links.get(j.parent)
        alone = root is not None and sum(k.parent == j.parent for k in robot.joints) == 1
        if root is None or j.parent in has_parent or not _massless(root) or not alone:
            raise ModelError(
                f"{source}: joint '{j.name}': a floating joint is supported only from a massless root link "
                "(such as 'world') to the vehicle, which then becomes the free-flying base"
            )
        robot.joints.remove(j)
        robot.links.remove(root)
    roots = [l for l in robot.links if l.name not in has_parent]
    if len(roots) == 1 and roots[0].name == "world" and _massless(roots[0]):
        out = [j for j in robot.joints if j.parent == "world"]
        if len(out) == 1 and out[0].type == "fixed":
            return out[0].child
    return None


def _finite(where: str, what: str, value, default: float, lo: float = -math.inf) -> float:
    if value is None:
        return default
    v = float(value)
    if math.isnan(v) or v < lo:
        raise ModelError(f"{where}: {what} must be a number >= {lo:g}, got {value}")
    return v


def _rate_limit(where: str, what: str, value, negative: dict) -> float:
    """An effort or velocity limit: infinite when absent or 0 (URDF's default) and when negative
    (SDF's "no limit", as SDF-to-URDF exports write it), then listed in ``negative``."""
    if value is not None and float(value) < 0:
        negative.setdefault(f"{what} = {float(value):g}", []).append(where.rpartition(": joint ")[2])
        return math.inf
    return _finite(where, f"limit {what}", value, math.inf, 0.0) or math.inf


def _joint(j, source: str, negative: dict) -> Joint:
    """A validated :class:`Joint` from a parsed URDF joint; negative rate limits are listed in
    ``negative`` (see :func:`_rate_limit`)."""
    where = f"{source}: joint '{j.name}'"
    origin = _pose(j.origin)
    if not np.all(np.isfinite(origin)):
        raise ModelError(f"{where}: <origin> has non-finite values")
    axis = np.array(j.axis if j.axis is not None else (1.0, 0.0, 0.0), float)
    limits = {}
    if j.type != "fixed":
        norm = np.linalg.norm(axis)
        if not np.isfinite(norm) or norm < 1e-12:
            raise ModelError(f"{where}: axis {axis.tolist()} has zero length")
        axis = axis / norm
        lim, dyn = j.limit, j.dynamics
        if lim is not None:
            if j.type != "continuous":
                limits["lower"] = _finite(where, "limit lower", lim.lower, -math.inf)
                limits["upper"] = _finite(where, "limit upper", lim.upper, math.inf)
                if limits["lower"] > limits["upper"]:
                    raise ModelError(f"{where}: limit lower = {limits['lower']} is above upper = {limits['upper']}")
                if limits["lower"] == limits["upper"] == 0.0:  # URDF's default for an absent range
                    del limits["lower"], limits["upper"]
            limits["effort"] = _rate_limit(where, "effort", lim.effort, negative)
            limits["velocity"] = _rate_limit(where, "velocity", lim.velocity, negative)
        if dyn is not None:
            limits["damping"] = _finite(where, "dynamics damping", dyn.damping, 0.0, 0.0)
            limits["friction"] = _finite(where, "dynamics friction", dyn.friction, 0.0, 0.0)
    return Joint(j.name, j.type, j.parent, j.child, origin, axis, **limits)


def _mesh_file(filename: str, folder: Path) -> Path:
    """A URDF mesh reference as a path: relative to ``folder``; ``package://PKG/REST`` as REST in the
    first folder named PKG, or holding PKG, from ``folder`` upwards (without a ROS package index)."""
    if not filename.startswith("package://"):
        return folder / filename.removeprefix("file://")
    pkg, _, rest = filename.removeprefix("package://").partition("/")
    for f in (folder, *folder.parents):
        candidates = [f / rest] if f.name == pkg else []
        for c in [*candidates, f / pkg / rest]:
            if c.is_file():
                return c
    return folder / rest


def _visuals(robot, folder: Path) -> tuple[Visual, ...]:
    """The links' ``<visual>`` elements; unknown geometry is left out."""
    colors = {m.name: m.color.rgba for m in robot.materials if m.color is not None}
    out = []
    for link in robot.links:
        for v in link.visuals:
            g = v.geometry
            if isinstance(g, urdf.Box):
                kind, size, mesh = "box", tuple(g.size), None
            elif isinstance(g, urdf.Cylinder):
                kind, size, mesh = "cylinder", (g.radius, g.length), None
            elif isinstance(g, urdf.Sphere):
                kind, size, mesh = "sphere", (g.radius,), None
            elif isinstance(g, urdf.Mesh):
                kind, size, mesh = "mesh", tuple(g.scale or (1.0, 1.0, 1.0)), _mesh_file(g.filename, folder)
            else:
                continue
            material = v.material
            rgba = None
            if material is not None:
                rgba = material.color.rgba if material.color is not None else colors.get(material.name)
            out.append(Visual(link.name, kind, tuple(map(float, size)), _pose(v.origin), mesh,
                              rgba=tuple(map(float, rgba)) if rgba else None))
    return tuple(out)


def describe_urdf(text: str, source: str = "<string>", base_link: str | None = None,
                  balance_inertia: bool = False) -> ModelDescription:
    """Parse and validate URDF text; raise :class:`ModelError` naming the element at fault. Mesh
    files are looked up beside ``source`` (the current folder for text). ``balance_inertia``: a
    link whose principal moments break the triangle inequality, in a body that does too, gets
    their mean (as MuJoCo's ``balanceinertia``), with a note; otherwise it is refused."""
    robot = _parse(text, source)
    link_names = [l.name for l in robot.links]
    joint_names = [j.name for j in robot.joints]
    if not link_names:
        raise ModelError(f"{source}: the robot has no links")
    for kind, names in (("link", link_names), ("joint", joint_names)):
        if any(not (name or "").strip() for name in names):
            k = next(i for i, name in enumerate(names) if not (name or "").strip())
            raise ModelError(f"{source}: {kind} {k + 1} (in file order) has an empty name: every {kind} needs one")
        dup = _duplicates(names)
        if dup:
            raise ModelError(f"{source}: duplicate {kind} name '{dup[0]}'")
    links = set(link_names)
    for j in robot.joints:
        for role, ln in (("parent", j.parent), ("child", j.child)):
            if ln not in links:
                raise ModelError(f"{source}: joint '{j.name}': unknown {role} link '{ln}'")
    if base_link is not None and base_link not in links:
        raise ModelError(f"{source}: base_link '{base_link}' is not a link of the model")
    held = _drop_world(robot, source)
    base_link = base_link or held
    link_names = [l.name for l in robot.links]

    parent_of: dict[str, str] = {}
    for j in robot.joints:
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

    if base_link is not None and base_link in parent_of:
        _reroot(robot, base_link, parent_of, source)
        link_names = [l.name for l in robot.links]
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
        if not np.isfinite(mass) or mass < 0:
            raise ModelError(f"{where}: mass must be zero or positive, got {mass} kg")
        I_local = np.zeros((3, 3)) if l.inertial.inertia is None else np.array(l.inertial.inertia.to_matrix(), float)
        T = _pose(l.inertial.origin)
        if not np.all(np.isfinite(T)):
            raise ModelError(f"{where}: <inertial><origin> has non-finite values")
        _check_inertia(where, I_local)
        bodies[l.name] = Body(l.name, mass, T[:3, 3].copy(), T[:3, :3] @ I_local @ T[:3, :3].T)

    negative: dict[str, list[str]] = {}
    joints = [_joint(j, source, negative) for j in robot.joints]
    notes = [f"{source}: limit {what} on joint{'s' if len(js) > 1 else ''} {', '.join(js)} read as no limit "
             "(SDF's convention)" for what, js in negative.items()]

    def inert(link: str) -> bool:
        b = bodies[link]
        return b.mass == 0 and not b.inertia.any() and all(inert(c.child) for c in children[link])

    for j in joints:
        if j.type != "fixed" and inert(j.child):
            raise ModelError(f"{source}: joint '{j.name}' moves no mass (link '{j.child}' and its children are massless)")
    if inert(base):
        raise ModelError(f"{source}: the model has no mass")
    if base_link is None:
        _check_virtual_chain(base, bodies, children, source)
    description = ModelDescription(robot.name, base, bodies, joints, source, _visuals(robot, Path(source).parent),
                                   tuple(notes))
    return _check_lumped(description, balance_inertia)


def _check_virtual_chain(root: str, bodies: dict[str, Body], children: dict[str, list], source: str) -> None:
    """Refuse a root that is a simulator's virtual positioning chain (massless links, each with one
    moving joint, down to the first link with mass) when base_link was not given: such joints
    repeat the free base's own motion, so the mass matrix would be singular. Name the link to give."""
    chain, link = [], root
    while bodies[link].mass == 0 and not bodies[link].inertia.any() and len(children[link]) == 1:
        j = children[link][0]
        if j.type == "fixed":
            break
        chain.append(j.name)
        link = j.child
    if chain and bodies[link].mass > 0:
        raise ModelError(
            f"{source}: the root link '{root}' has no mass and joint{'s' if len(chain) > 1 else ''} "
            f"{', '.join(repr(n) for n in chain)} through massless links move link '{link}' as the free base already "
            f"does (a simulator's virtual positioning chain); give base_link='{link}' (the base is always free-flying, "
            "the chain is then dropped)")


def read_text(path: Path) -> str:
    """A model file's text; ModelError naming the file if it cannot be read."""
    return io_read_text(path, ModelError, "a model file")


def describe_file(path, base_link: str | None = None, balance_inertia: bool = False) -> ModelDescription:
    """Read and validate a URDF file (see :func:`describe_urdf`)."""
    path = Path(path)
    return describe_urdf(read_text(path), str(path), base_link, balance_inertia)
