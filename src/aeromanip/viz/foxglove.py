"""A run as an MCAP log for Foxglove: frame transforms for its 3-D panel, the recorded channels for plots.

Messages are JSON with JSON-schema schemas (Foxglove's well-known ``foxglove.*`` schemas by
name, so its 3-D panel draws them), one message per channel per recorded sample, at the sample's
time (ns from the run's start):

* ``/tf`` (``foxglove.FrameTransforms``): ``world`` -> the base link (base origin ``p0_*``,
  attitude ``q*``), and the base link -> every other link of the description (its pose in the
  base frame at the recorded joints);
* ``/com``, ``/com_ref``, ``/tip``, ``/tip_ref`` (``foxglove.PoseInFrame`` in ``world``, identity
  orientation): the tracked system CoM, the tip and their references (m);
* ``/rotors`` (``aeromanip.RotorCommands``): the rotor variables (``w_i`` rad/s or ``f_i`` N),
  with rotors;
* ``/lyapunov`` (``aeromanip.Lyapunov``): the law's ``V`` and ``Vdot_design``;
* ``/trajectory`` (``aeromanip.Sample``): every column of ``trajectory.csv``, by name.

Floats are written by Python's ``repr`` (as the CSV is), so values read back are the same bits;
NaN and infinity, which JSON lacks, as null.
"""

from __future__ import annotations

import json

import casadi as ca
import numpy as np

from aeromanip.io import atomic_path
from aeromanip.lie import quat_from_rot
from aeromanip.model.names import joint_suffixes
from aeromanip.sim.result import Result, strict_json

WORLD = "world"

_NUMBER = {"type": "number"}
_TIME = {"type": "object", "title": "time", "properties": {"sec": {"type": "integer", "minimum": 0},
                                                        "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}}
_VECTOR3 = {"type": "object", "title": "foxglove.Vector3", "properties": {a: _NUMBER for a in "xyz"}}
_QUATERNION = {"type": "object", "title": "foxglove.Quaternion", "properties": {a: _NUMBER for a in "xyzw"}}
_FRAME_TRANSFORM = {"type": "object", "title": "foxglove.FrameTransform", "properties": {
    "timestamp": _TIME, "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
    "translation": _VECTOR3, "rotation": _QUATERNION}}
SCHEMAS = {
    "foxglove.FrameTransforms": {"type": "object", "title": "foxglove.FrameTransforms", "properties": {
        "transforms": {"type": "array", "items": _FRAME_TRANSFORM}}},
    "foxglove.PoseInFrame": {"type": "object", "title": "foxglove.PoseInFrame", "properties": {
        "timestamp": _TIME, "frame_id": {"type": "string"},
        "pose": {"type": "object", "title": "foxglove.Pose", "properties": {"position": _VECTOR3, "orientation": _QUATERNION}}}},
    "aeromanip.RotorCommands": {"type": "object", "title": "aeromanip.RotorCommands", "properties": {
        "timestamp": _TIME, "names": {"type": "array", "items": {"type": "string"}},
        "unit": {"type": "string"}, "values": {"type": "array", "items": _NUMBER}}},
    "aeromanip.Lyapunov": {"type": "object", "title": "aeromanip.Lyapunov", "properties": {
        "timestamp": _TIME, "V": _NUMBER, "Vdot_design": _NUMBER}},
    "aeromanip.Sample": {"type": "object", "title": "aeromanip.Sample",
                         "description": "every column of trajectory.csv (SI units, radians)",
                         "additionalProperties": _NUMBER},
}


def link_poses(model, r: np.ndarray) -> dict[str, np.ndarray]:
    """Pose of every link but the base in the base frame at joint samples ``r`` (n x N): per link
    a 7 x N array of position (m) and quaternion ``(w, x, y, z)``, from one mapped CasADi call."""
    links = [f for f in model.frame_names if f != model.description.base]
    if not links:
        return {}
    q = ca.SX.sym("r", model.n)
    rows = []
    for name in links:
        T = model.f_frame_pose(name)(q)
        rows += [T[:3, 3], quat_from_rot(T[:3, :3])]
    fn = ca.Function("link_poses", [q], [ca.vertcat(*rows)]).map(r.shape[1])
    out = np.array(fn(r)).reshape(len(links), 7, -1)
    return dict(zip(links, out))


def _time(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _pose(frame: str, stamp: dict, p) -> dict:
    return {"timestamp": stamp, "frame_id": frame,
            "pose": {"position": dict(zip("xyz", p)), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}


def _transform(stamp, parent, child, p, q) -> dict:
    return {"timestamp": stamp, "parent_frame_id": parent, "child_frame_id": child,
            "translation": dict(zip("xyz", p)), "rotation": {"x": q[1], "y": q[2], "z": q[3], "w": q[0]}}


def write_mcap(model, result: Result, path) -> None:
    """Write ``result`` (a run of ``model``) as an MCAP file of the channels above, atomically."""
    from mcap.writer import Writer

    d = result.data
    # Python floats, whose repr round-trips; None for NaN and infinity
    cols = {c: strict_json(np.asarray(d[c], float).tolist()) for c in result.columns}
    t = cols["t"]
    N = len(t)
    suffix = joint_suffixes(model.joint_names)
    joints = np.array([d[f"r{suffix[j]}"] for j in model.joint_names], float).reshape(model.n, N)
    links = {k: v.T.tolist() for k, v in link_poses(model, joints).items()}
    base = model.description.base
    rotor_names = result.of_kind("rotor")
    rotors = bool(rotor_names)
    unit = ("rotor speed [rad/s]" if result.units[rotor_names[0]] == "rad/s" else "rotor thrust [N]") if rotors else ""
    points = [(f"/{n}", n) for n in ("com", "com_ref", "tip", "tip_ref") if f"{n}_x" in cols]
    with atomic_path(path) as tmp, tmp.open("wb") as fh:
        writer = Writer(fh)
        writer.start(profile="", library="aeromanip")
        schema = {name: writer.register_schema(name, "jsonschema", json.dumps(s).encode()) for name, s in SCHEMAS.items()}
        channels = [("/tf", "foxglove.FrameTransforms")] + [(topic, "foxglove.PoseInFrame") for topic, _ in points]
        channels += [("/rotors", "aeromanip.RotorCommands")] if rotors else []
        channels += [("/lyapunov", "aeromanip.Lyapunov")] if "V" in cols else []
        channels += [("/trajectory", "aeromanip.Sample")]
        ids = {topic: writer.register_channel(topic, "json", schema[s]) for topic, s in channels}
        for k in range(N):
            ns = round(t[k] * 1e9)
            stamp = _time(ns)
            q = [cols[c][k] for c in ("qw", "qx", "qy", "qz")]
            tf = [_transform(stamp, WORLD, base, [cols[f"p0_{a}"][k] for a in "xyz"], q)]
            tf += [_transform(stamp, base, name, pose[k][:3], pose[k][3:]) for name, pose in links.items()]
            messages = [("/tf", {"transforms": tf})]
            messages += [(topic, _pose(WORLD, stamp, [cols[f"{n}_{a}"][k] for a in "xyz"])) for topic, n in points]
            if rotors:
                messages.append(("/rotors", {"timestamp": stamp, "names": rotor_names, "unit": unit,
                                             "values": [cols[c][k] for c in rotor_names]}))
            if "V" in cols:
                messages.append(("/lyapunov", {"timestamp": stamp, "V": cols["V"][k], "Vdot_design": cols["Vdot_design"][k]}))
            messages.append(("/trajectory", {c: cols[c][k] for c in result.columns}))
            for topic, msg in messages:
                writer.add_message(ids[topic], log_time=ns, publish_time=ns, sequence=k,
                                   data=json.dumps(msg, allow_nan=False).encode())
        writer.finish()
