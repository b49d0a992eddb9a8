"""The vehicle's drawable geometry: the description's visuals as triangle meshes in their links'
frames (primitives, STL meshes, and with ``trimesh`` the other mesh formats), the rotor discs,
and sticks joint to joint for links without any; shared by the replay page and the video."""

from __future__ import annotations

import os
import re
import sysconfig
from pathlib import Path

import numpy as np

ROTOR_RGBA = (31 / 255, 119 / 255, 180 / 255, 0.45)
_SEGMENTS = 24  # facets around cylinders and spheres
MESH_PATH = "AEROMANIP_MESH_PATH"  # folders searched for mesh files the description's paths miss


def mesh_roots() -> list[Path]:
    """Folders searched for a mesh file that is not where the description says: those of
    ``$AEROMANIP_MESH_PATH`` and ``$ROS_PACKAGE_PATH`` (os.pathsep-separated), each
    ``$AMENT_PREFIX_PATH`` prefix's ``share``, and the ``share`` folder of pip-installed ROS-style
    packages (``cmeel.prefix``, e.g. example-robot-data's)."""
    roots = [Path(p) for var in (MESH_PATH, "ROS_PACKAGE_PATH") for p in os.environ.get(var, "").split(os.pathsep) if p]
    roots += [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    roots.append(Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share")
    return [r for r in roots if r.is_dir()]


def find_mesh(path: Path) -> Path | None:
    """``path`` if it is a file, else the first file found under :func:`mesh_roots` whose path ends
    with the longest tail of ``path`` (a ``package://`` reference resolved without a ROS package
    index: ``robots/x/meshes/a.dae`` under a root, or under a package folder in it), else None."""
    if path.is_file():
        return path
    parts = path.parts
    for k in range(1, len(parts)):
        tail = Path(*parts[k:])
        for root in mesh_roots():
            for base in (root, *(d for d in root.iterdir() if d.is_dir())):
                if (base / tail).is_file():
                    return base / tail
    return None


def read_mesh(path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (file units) and triangles of a mesh file: STL read here, other formats (COLLADA
    ``.dae``, OBJ, ...) with ``trimesh`` (the ``video`` extra); ValueError naming the file otherwise."""
    path = Path(path)
    if path.suffix.lower() == ".stl":
        return read_stl(path)
    try:
        import trimesh
    except ImportError:
        raise ValueError(f"{path}: reading {path.suffix} meshes needs trimesh (pip install 'aeromanip[video]')") from None
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as e:  # trimesh's loaders raise many kinds
        raise ValueError(f"{path}: cannot read the mesh: {e}") from None
    if not len(mesh.faces):
        raise ValueError(f"{path}: the mesh has no triangles")
    return np.asarray(mesh.vertices, float), np.asarray(mesh.faces, int)


def read_stl(path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (k x 3, in the file's units) and triangles (index triples) of an ASCII or binary
    STL file, with coincident vertices merged; ValueError naming the file if it holds no triangles
    or a broken one."""
    data = Path(path).read_bytes()
    count = int.from_bytes(data[80:84], "little") if len(data) >= 84 else -1
    if len(data) == 84 + 50 * count:  # binary; its header may start with "solid" too
        record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
        tri = np.frombuffer(data, record, count, offset=84)["v"]
    else:
        found = re.findall(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)
        try:
            tri = np.array(found, float).reshape(-1, 3, 3)
        except ValueError:
            tri = np.zeros((0, 3, 3))
        if len(found) != 3 * len(tri) or not len(tri):
            raise ValueError(f"{path}: not an STL file (no complete triangles of vertices)")
    vertices, index = np.unique(tri.reshape(-1, 3).astype(float), axis=0, return_inverse=True)
    return vertices, index.reshape(-1, 3)


def _box(size) -> tuple[np.ndarray, np.ndarray]:
    """Box of full extents ``size`` (m) centred at the origin."""
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]) * size
    faces = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
             [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    return corners, np.array(faces)


def _cylinder(radius: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed cylinder along z, centred at the origin (m)."""
    a = np.linspace(0, 2 * np.pi, _SEGMENTS, endpoint=False)
    ring = np.c_[radius * np.cos(a), radius * np.sin(a)]
    n = _SEGMENTS
    vertices = np.r_[np.c_[ring, np.full(n, -length / 2)], np.c_[ring, np.full(n, length / 2)], [[0, 0, -length / 2], [0, 0, length / 2]]]
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [[i, j, n + j], [i, n + j, n + i], [2 * n, j, i], [2 * n + 1, n + i, n + j]]
    return vertices, np.array(faces)


def _ellipsoid(radii) -> tuple[np.ndarray, np.ndarray]:
    """Ellipsoid with semi-axes ``radii`` (m) centred at the origin, as a latitude-longitude mesh."""
    n, m = _SEGMENTS, _SEGMENTS // 2
    lon = np.linspace(0, 2 * np.pi, n, endpoint=False)
    lat = np.linspace(-np.pi / 2, np.pi / 2, m + 1)[1:-1]
    ring = np.array([[np.cos(b) * np.cos(a), np.cos(b) * np.sin(a), np.sin(b)] for b in lat for a in lon])
    vertices = np.r_[ring, [[0, 0, -1], [0, 0, 1]]] * radii
    south, north, faces = len(ring), len(ring) + 1, []
    for i in range(n):
        j = (i + 1) % n
        faces += [[south, j, i], [north, (m - 2) * n + i, (m - 2) * n + j]]
        for row in range(m - 2):
            a, b = row * n, (row + 1) * n
            faces += [[a + i, a + j, b + j], [a + i, b + j, b + i]]
    return vertices, np.array(faces)


def _merge(*parts) -> tuple[np.ndarray, np.ndarray]:
    """One mesh from several (vertices, faces) pairs."""
    offsets = np.cumsum([0] + [len(v) for v, _ in parts])
    return np.vstack([v for v, _ in parts]), np.vstack([f + o for (_, f), o in zip(parts, offsets)])


def visual_mesh(visual) -> tuple[np.ndarray, np.ndarray] | None:
    """A visual's mesh in its own frame (m), or None for a mesh file that is missing or unreadable
    (see :func:`find_mesh`, :func:`read_mesh`)."""
    s = visual.size
    if visual.kind == "box":
        return _box(np.array(s))
    if visual.kind == "cylinder":
        return _cylinder(*s)
    if visual.kind in ("sphere", "ellipsoid"):
        return _ellipsoid(np.broadcast_to(s, 3))
    if visual.kind == "capsule":
        cap = _ellipsoid(np.full(3, s[0]))
        return _merge(_cylinder(*s), *((cap[0] + [0, 0, z], cap[1]) for z in (-s[1] / 2, s[1] / 2)))
    if visual.vertices is not None:
        return visual.vertices * s, visual.faces
    path = find_mesh(visual.mesh) if visual.mesh is not None else None
    if path is None:
        return None
    try:
        vertices, faces = read_mesh(path)
    except (OSError, ValueError):
        return None  # drawn as a stick and listed as skipped, like a missing file
    return vertices * s, faces


def _in_frame(pose: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    return vertices @ pose[:3, :3].T + pose[:3, 3]


def visual_parts(model) -> tuple[list[dict], list[str]]:
    """The description's visuals as meshes (dicts of ``link``, ``vertices`` in that link's frame,
    m, ``faces`` and ``rgba``, None where the file gives no colour), and the mesh files left out
    (missing or unreadable)."""
    parts, skipped = [], []
    for v in model.description.visuals:
        shape = visual_mesh(v)
        if shape is None:
            skipped += [str(v.mesh)] if str(v.mesh) not in skipped else []
            continue
        parts.append(dict(link=v.link, vertices=_in_frame(v.pose, shape[0]), faces=shape[1], rgba=v.rgba))
    return parts, skipped


def rotor_discs(model) -> list[dict]:
    """A thin disc of the propeller's radius per rotor (none where the radius is unknown), in the base frame."""
    discs = []
    for rotor in model.rotors.rotors if model.rotors is not None else ():
        if rotor.radius <= 0:
            continue
        z = np.asarray(rotor.axis, float)
        x = np.cross(z, [1.0, 0, 0] if abs(z[0]) < 0.9 else [0, 1.0, 0])
        x /= np.linalg.norm(x)
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = np.c_[x, np.cross(z, x), z], rotor.position
        disc = _cylinder(rotor.radius, 0.004)
        discs.append(dict(link=model.description.base, vertices=_in_frame(pose, disc[0]), faces=disc[1], rgba=ROTOR_RGBA))
    return discs


def sticks(model, drawn: set[str]) -> list[tuple[str, np.ndarray]]:
    """Segments as (link, point in that link's frame) pairs, two per segment: each joint of a link
    without drawn geometry, from the link's origin to its child's, and the rotor spokes."""
    ends = []
    for j in model.description.joints:
        if j.parent not in drawn:
            ends += [(j.parent, np.zeros(3)), (j.child, np.zeros(3))]
    if model.rotors is not None:
        base = model.description.base
        for rotor in model.rotors.rotors:
            ends += [(base, np.zeros(3)), (base, np.asarray(rotor.position, float))]
    return ends
