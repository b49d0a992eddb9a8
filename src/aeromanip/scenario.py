"""Scenario files (TOML): model, controller, reference and initial offsets; validated up front.

Every error is a :class:`ScenarioError` that names the file and the key, raised before any
symbolic work or simulation. Paths inside a scenario are relative to the file.
"""

from __future__ import annotations

import time
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import casadi as ca
import numpy as np

from aeromanip.control import KINDS, RETRACTION_NAMES, GainError, Gains, Reference, make_controller
from aeromanip.control.core import target_fn
from aeromanip.control.tip import PlanarTwoLinkIK, TipError, tip_targets
from aeromanip.dynamics.euler import rot_xyz
from aeromanip.errors import Error
from aeromanip.model import Model, ModelError, load_mjcf, load_urdf
from aeromanip.model.presets import PRESETS
from aeromanip.reference import MinSnap
from aeromanip.rotors import LayoutError, Rotor, RotorLayout
from aeromanip.rotors import Actuators
from aeromanip.sim.closed_loop import run
from aeromanip.model.state import StateLayout
from aeromanip.sim.result import Result


class ScenarioError(Error, ValueError):
    """A scenario is invalid; the message names the file and the key."""


_TOP = {"duration", "dt", "control_dt", "model", "controller", "reference", "initial", "actuators", "plant"}
_SECTIONS = {
    "model": {"preset", "urdf", "mjcf", "base_link", "tip_frame"},
    "controller": {"kind", "retraction", "gains"},
    "reference": {
        "com_times", "com_points", "yaw_times", "yaw_values", "joint_times", "joint_values",
        "tip_times", "tip_points", "c2_sign", "elbow_sign",
    },
    "initial": {"com_offset", "rpy_offset", "joint_offset"},
    "actuators": {"layout", "rotors", "arm_length", "kt", "km", "min_speed", "max_speed", "radius", "time_constant"},
    "plant": {"joint_friction"},
}
_ROTOR_KEYS = {"position", "frame", "axis", "spin", "kt", "km", "min_speed", "max_speed", "radius"}


@dataclass
class Scenario:
    """A validated scenario. ``model`` is built; the controller is built by :func:`simulate`."""

    path: Path
    duration: float
    dt: float
    control_dt: float | None
    model: Model
    model_name: str
    tip_frame: str | None
    kind: str
    retraction: str | None
    gains: Gains
    reference: Reference
    com_offset: np.ndarray
    rpy_offset: np.ndarray
    joint_offset: np.ndarray
    actuators: Actuators | None = None
    tip_ik: PlanarTwoLinkIK | None = None
    branch: tuple[float, float] | None = None  # (c2_sign, elbow_sign) of the tip IK
    joint_losses: bool = False  # the plant applies the description's joint damping and friction
    raw: dict = field(repr=False, default_factory=dict)

    @property
    def notes(self) -> list[str]:
        """One-line remarks on what the run leaves out."""
        notes = list(self.model.notes)
        lossy = [j.name for j in self.model.joints if j.damping > 0 or j.friction > 0]
        if lossy and not self.joint_losses:
            notes.append(f"{self.model_name} gives joint damping or friction ({', '.join(lossy)}); the plant leaves "
                         "them out (set [plant] joint_friction = true to apply them)")
        return notes

    @property
    def targets(self):
        """The controllers' ``targets`` hook: tip IK, or None for heading and joint references."""
        if self.tip_ik is None:
            return None
        return tip_targets(self.tip_ik, self.reference, *self.branch)


class _Reader:
    def __init__(self, path: Path, data: dict):
        self.path, self.data = path, data

    def fail(self, key: str, msg: str):
        raise ScenarioError(f"{self.path}: {key}: {msg}")

    def section(self, name: str, required: bool) -> dict:
        if name not in self.data:
            if required:
                self.fail(f"[{name}]", "missing section")
            return {}
        sec = self.data[name]
        if not isinstance(sec, dict):
            self.fail(name, "must be a table")
        for k in sec:
            if k not in _SECTIONS[name]:
                self.fail(f"{name}.{k}", f"unknown key (known: {', '.join(sorted(_SECTIONS[name]))})")
        return sec

    def number(self, sec: dict, key: str, where: str, default=None, positive=True) -> float | None:
        if key not in sec:
            if default is None:
                self.fail(where, "missing key")
            return default
        v = sec[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            self.fail(where, f"must be a number, got {v!r}")
        if positive and v <= 0:
            self.fail(where, f"must be positive, got {v}")
        return float(v)

    def array(self, sec: dict, key: str, where: str, shape) -> np.ndarray:
        v = sec[key]
        desc = {1: "a list of {0} numbers", 2: "a list of {1}-vectors"}[len(shape)].format(*shape)
        desc = desc.replace("a list of None numbers", "a list of numbers")
        try:
            a = np.array(v, dtype=float)
        except (TypeError, ValueError):
            self.fail(where, f"expected {desc}, got {v!r}")
        want = tuple(s if s is not None else a.shape[i] if i < a.ndim else -1 for i, s in enumerate(shape))
        if a.shape != want or not np.all(np.isfinite(a)):
            self.fail(where, f"expected {desc}, got {v!r}")
        return a

    def waypoints(self, sec: dict, tkey: str, vkey: str, width: int, name: str):
        if (tkey in sec) != (vkey in sec):
            missing = vkey if tkey in sec else tkey
            self.fail(f"reference.{missing}", f"missing key (given together with reference.{tkey if missing == vkey else vkey})")
        if tkey not in sec:
            return None
        times = self.array(sec, tkey, f"reference.{tkey}", (None,))
        if vkey == "yaw_values":
            values = self.array(sec, vkey, f"reference.{vkey}", (None,)).reshape(-1, 1)
        else:
            values = self.array(sec, vkey, f"reference.{vkey}", (None, width))
        if len(times) < 2:
            self.fail(f"reference.{tkey}", f"needs at least two times, got {len(times)}")
        if values.shape[0] != len(times):
            self.fail(f"reference.{vkey}", f"has {values.shape[0]} entries but reference.{tkey} has {len(times)}")
        bad = np.flatnonzero(np.diff(times) <= 0)
        if bad.size:
            k = int(bad[0])
            self.fail(f"reference.{tkey}", f"times must increase (entry {k} = {times[k]} is followed by {times[k + 1]})")
        return MinSnap(times, values, name)


def load_scenario(path) -> Scenario:
    """Read and validate a scenario TOML file; build its model. Raises :class:`ScenarioError`."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ScenarioError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: not valid TOML: {e}") from None
    rd = _Reader(path, data)
    for k in data:
        if k not in _TOP:
            rd.fail(k, f"unknown key (known: {', '.join(sorted(_TOP))})")
    duration = rd.number(data, "duration", "duration")
    dt = rd.number(data, "dt", "dt")
    control_dt = rd.number(data, "control_dt", "control_dt", default=0.0) or None
    if control_dt is not None:
        ratio = control_dt / dt
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            rd.fail("control_dt", f"must be a whole multiple of dt = {dt}, got {control_dt}")
    if dt > duration:
        rd.fail("dt", f"is longer than duration = {duration}")

    msec = rd.section("model", True)
    given = [k for k in ("preset", "urdf", "mjcf") if k in msec]
    if len(given) != 1:
        rd.fail("model", "give exactly one of model.preset, model.urdf and model.mjcf")
    if "preset" in msec:
        name = msec["preset"]
        if name not in PRESETS:
            rd.fail("model.preset", f"unknown preset {name!r} (known: {', '.join(PRESETS)})")
        if "base_link" in msec:
            rd.fail("model.base_link", "applies to model.urdf and model.mjcf only")
        model, model_name = PRESETS[name](), name
    else:
        key = given[0]
        file = path.parent / str(msec[key])
        try:
            model = (load_urdf if key == "urdf" else load_mjcf)(file, base_link=msec.get("base_link"))
        except ModelError as e:
            rd.fail(f"model.{key}", str(e))
        model_name = str(file)
    tip_frame = msec.get("tip_frame", "tip" if "tip" in model.frame_names else None)
    if tip_frame is not None and tip_frame not in model.frame_names:
        rd.fail("model.tip_frame", f"no frame {tip_frame!r} in the model (frames: {', '.join(model.frame_names)})")

    csec = rd.section("controller", False)
    kind = csec.get("kind", "geometric")
    if kind not in KINDS:
        rd.fail("controller.kind", f"unknown kind {kind!r} (known: {', '.join(KINDS)})")
    retraction = csec.get("retraction", "cay" if kind == "geometric" else None)
    if kind == "geometric" and retraction not in RETRACTION_NAMES:
        rd.fail("controller.retraction", f"unknown retraction {retraction!r} (known: {', '.join(RETRACTION_NAMES)})")
    if kind == "euler" and "retraction" in csec:
        rd.fail("controller.retraction", "applies to kind = 'geometric' only")
    gsec = csec.get("gains", {})
    if not isinstance(gsec, dict):
        rd.fail("controller.gains", "must be a table")
    try:
        gains = Gains.build(model, **gsec)
    except GainError as e:
        raise ScenarioError(f"{path}: {e}") from None

    rsec = rd.section("reference", True)
    n = model.n
    for key in ("com_times", "com_points"):
        if key not in rsec:
            rd.fail(f"reference.{key}", "missing key")
    com = rd.waypoints(rsec, "com_times", "com_points", 3, "com")
    yaw = rd.waypoints(rsec, "yaw_times", "yaw_values", 1, "yaw") or MinSnap.hold([0.0], "yaw")

    isec = rd.section("initial", False)
    offs = {}
    for key, size in (("com_offset", 3), ("rpy_offset", 3), ("joint_offset", n)):
        offs[key] = rd.array(isec, key, f"initial.{key}", (size,)) if key in isec else np.zeros(size)
    joints = rd.waypoints(rsec, "joint_times", "joint_values", n, "joints")
    tip = rd.waypoints(rsec, "tip_times", "tip_points", 3, "tip")
    tip_ik, branch = None, None
    if tip is None:
        for key in ("c2_sign", "elbow_sign"):
            if key in rsec:
                rd.fail(f"reference.{key}", "applies with tip_times and tip_points only")
    else:
        for key in ("joint_times", "yaw_times"):
            if key in rsec:
                rd.fail(f"reference.{key}", "cannot be given with tip tracking: the tip IK sets the joints and heading")
        if tip_frame is None:
            rd.fail("model.tip_frame", "tip tracking needs a tip frame")
        try:
            tip_ik = PlanarTwoLinkIK.from_model(model, tip_frame)
        except TipError as e:
            rd.fail("reference.tip_points", str(e))
        signs = {}
        for key in ("c2_sign", "elbow_sign"):
            v = rsec.get(key, "auto")
            if v not in ("auto", 1, -1):
                rd.fail(f"reference.{key}", f"must be 1, -1 or \"auto\", got {v!r}")
            signs[key] = v
        ts = np.linspace(0.0, duration, int(round(duration / dt)) + 1)
        tt = ca.SX.sym("t")
        dist = ca.Function("d", [tt], [ca.norm_2(tip.expr(tt) - com.expr(tt))]).map(len(ts))
        try:
            tip_ik.check_reach(ts, np.array(dist(ts.reshape(1, -1))).ravel())
        except TipError as e:
            rd.fail("reference.tip_points", str(e))
    if joints is None:
        joints = MinSnap.hold(np.zeros(n), "joints")
    elif n:
        _check_joint_limits(rd, model, joints, duration, dt)
    reference = Reference(com, yaw, joints, tip)
    if tip_ik is not None:
        branch = _choose_branch(model, reference, gains, tip_ik, signs, offs["com_offset"])
    actuators = _actuators(rd, model) if "actuators" in data else None
    psec = rd.section("plant", False)
    losses = psec.get("joint_friction", False)
    if not isinstance(losses, bool):
        rd.fail("plant.joint_friction", f"must be true or false, got {losses!r}")
    return Scenario(path, duration, dt, control_dt, model, model_name, tip_frame, kind, retraction, gains, reference,
                    offs["com_offset"], offs["rpy_offset"], offs["joint_offset"], actuators, tip_ik, branch, losses, data)


def _check_joint_limits(rd: _Reader, model: Model, joints: MinSnap, duration: float, dt: float) -> None:
    """The joint reference must stay within the description's position limits at every step."""
    ts = np.linspace(0.0, duration, int(round(duration / dt)) + 1)
    tt = ca.SX.sym("t")
    r_d = np.array(ca.Function("r_d", [tt], [joints.expr(tt)]).map(len(ts))(ts.reshape(1, -1)))
    lower = np.array([j.lower for j in model.joints])[:, None]
    upper = np.array([j.upper for j in model.joints])[:, None]
    bad = (r_d < lower) | (r_d > upper)
    if bad.any():
        k = int(np.argmax(bad.any(axis=0)))
        i = int(np.argmax(bad[:, k]))
        j = model.joints[i]
        rd.fail("reference.joint_values", f"t = {ts[k]:.4f} s: the reference of joint '{j.name}' is {r_d[i, k]:.4f}, "
                f"outside its limits [{j.lower:g}, {j.upper:g}] in {model.description.source}")


def _actuators(rd: _Reader, model: Model) -> Actuators:
    """[actuators]: a layout preset, an explicit list of rotors, or the model's own layout."""
    sec = rd.section("actuators", False)
    tc = rd.number(sec, "time_constant", "actuators.time_constant", default=0.0, positive=False)
    if tc < 0:
        rd.fail("actuators.time_constant", f"must not be negative, got {tc}")
    if "layout" in sec and "rotors" in sec:
        rd.fail("actuators", "give actuators.layout or actuators.rotors, not both")
    try:
        if "rotors" in sec:
            if not isinstance(sec["rotors"], list) or not sec["rotors"]:
                rd.fail("actuators.rotors", "must be a non-empty array of tables")
            rotors = []
            for i, rs in enumerate(sec["rotors"], 1):
                where = f"actuators.rotors[{i}]"
                for k in rs:
                    if k not in _ROTOR_KEYS:
                        rd.fail(f"{where}.{k}", f"unknown key (known: {', '.join(sorted(_ROTOR_KEYS))})")
                if "frame" in rs and "position" in rs:
                    rd.fail(where, "give frame or position, not both")
                for k in ("spin", "kt", "km", "min_speed", "max_speed") + (() if "frame" in rs else ("position",)):
                    if k not in rs:
                        rd.fail(f"{where}.{k}", "missing key")
                axis = rd.array(rs, "axis", f"{where}.axis", (3,)) if "axis" in rs else np.array([0.0, 0.0, 1.0])
                if "frame" in rs:
                    position, axis = _frame_rotor(rd, model, str(rs["frame"]), axis, f"{where}.frame")
                else:
                    position = rd.array(rs, "position", f"{where}.position", (3,))
                rotors.append(Rotor(position, axis, int(rs["spin"]),
                                    rd.number(rs, "kt", f"{where}.kt"), rd.number(rs, "km", f"{where}.km", positive=False),
                                    rd.number(rs, "min_speed", f"{where}.min_speed", positive=False),
                                    rd.number(rs, "max_speed", f"{where}.max_speed"),
                                    rd.number(rs, "radius", f"{where}.radius", default=0.0, positive=False)))
            layout = RotorLayout(tuple(rotors))
        elif "layout" in sec:
            args = {k: rd.number(sec, k, f"actuators.{k}", positive=k not in ("km", "min_speed"))
                    for k in ("arm_length", "kt", "km", "min_speed", "max_speed")}
            args["radius"] = rd.number(sec, "radius", "actuators.radius", default=0.0, positive=False)
            layout = RotorLayout.preset(str(sec["layout"]), **args)
        else:
            if model.rotors is None:
                why = "".join(f" ({note})" for note in model.notes)
                rd.fail("actuators", f"the model has no rotor layout{why}: give actuators.layout or actuators.rotors")
            layout = model.rotors
            for k in ("arm_length", "kt", "km", "radius"):
                if k in sec:
                    rd.fail(f"actuators.{k}", "applies with actuators.layout only")
            if ("min_speed" in sec or "max_speed" in sec) and not layout.speed_based:
                rd.fail("actuators", "min_speed and max_speed apply to rotors known by speed; the model's are known only by thrust")
            if "min_speed" in sec or "max_speed" in sec:
                lo = rd.number(sec, "min_speed", "actuators.min_speed", default=-1.0, positive=False)
                hi = rd.number(sec, "max_speed", "actuators.max_speed", default=-1.0, positive=False)
                layout = RotorLayout(tuple(replace(r, min_speed=r.min_speed if lo < 0 else lo, max_speed=r.max_speed if hi < 0 else hi)
                                           for r in layout.rotors), layout.name)
    except LayoutError as e:
        rd.fail("actuators", str(e))
    return Actuators(layout, tc)


def _frame_rotor(rd: _Reader, model: Model, frame: str, axis: np.ndarray, where: str):
    """Position (m) and thrust axis (base frame) of a rotor on ``frame``: its origin and ``axis``
    (frame coordinates) at r = 0. The frame must not move with a joint: rotors are fixed to the base."""
    if frame not in model.frame_names:
        rd.fail(where, f"no frame {frame!r} in the model (frames: {', '.join(model.frame_names)})")
    pose = model.f_frame_pose(frame)
    moving = sorted(set(pose.jac_sparsity(0, 0).get_col()))
    if moving:
        joints = ", ".join(repr(model.joint_names[j]) for j in moving)
        rd.fail(where, f"frame {frame!r} moves with joint{'s' if len(moving) > 1 else ''} {joints}: a rotor must be fixed to the base "
                       "(on links behind fixed joints only)")
    T = np.array(pose(np.zeros(model.n)))
    return T[:3, 3], T[:3, :3] @ axis


def _evaluate(expr) -> np.ndarray:
    return np.array(ca.Function("f", [], [expr])()["o0"])


def _start_targets(model, reference, gains, com_offset, targets=None):
    """(R_d, r_d) at t = 0 with the vehicle at rest at the offset CoM."""
    com0 = _evaluate(reference.com.expr(ca.DM(0.0))).ravel() + com_offset
    R_d, r_d = target_fn(model, reference, gains, targets)(0.0, com0, np.zeros(3), reference.values)
    return np.array(R_d), np.array(r_d).ravel()


def _choose_branch(model, reference, gains, ik, signs, com_offset):
    """Fixed IK branch for the run: the given signs, else nearest to the level zero-joint pose."""
    R_seed, _ = _start_targets(model, reference, gains, com_offset)
    best = None
    for c2 in ([signs["c2_sign"]] if signs["c2_sign"] != "auto" else [1.0, -1.0]):
        for el in ([signs["elbow_sign"]] if signs["elbow_sign"] != "auto" else [1.0, -1.0]):
            R_d, r_d = _start_targets(model, reference, gains, com_offset, tip_targets(ik, reference, c2, el))
            angle = np.arccos(np.clip((np.trace(R_seed.T @ R_d) - 1) / 2, -1, 1))
            cost = angle + np.linalg.norm(np.angle(np.exp(1j * r_d)))
            if best is None or cost < best[0]:
                best = (cost, (float(c2), float(el)))
    return best[1]


def initial_state_fn(scenario: Scenario) -> ca.Function:
    """CasADi function (com_offset, rpy_offset, joint_offset, reference values) -> plant state at
    t = 0, at rest.

    The CoM, attitude and joints are offset from the reference at t = 0 (with tip tracking, from
    the IK solution of the run's branch); the attitude offset is XYZ angles (10) after R_d.
    """
    model, ref = scenario.model, scenario.reference
    dc, drpy, dr = ca.SX.sym("com_offset", 3), ca.SX.sym("rpy_offset", 3), ca.SX.sym("joint_offset", model.n)
    com0 = ref.com_expr(ca.DM(0.0)) + dc
    R_d, r_d = target_fn(model, ref, scenario.gains, scenario.targets)(0.0, com0, ca.DM.zeros(3), ref.symbol)
    r0 = r_d + dr
    R0 = R_d @ rot_xyz(drpy)
    p0 = com0 - R0 @ model.f_com(r0)
    x0 = StateLayout(model.n).join(p0, R0, r0, ca.DM.zeros(model.nv))
    return ca.Function("initial_state", [dc, drpy, dr, ref.symbol], [x0])


def initial_state(scenario: Scenario) -> np.ndarray:
    """Plant state at t = 0 for the scenario's [initial] offsets (see :func:`initial_state_fn`)."""
    fn = initial_state_fn(scenario)
    return np.array(fn(scenario.com_offset, scenario.rpy_offset, scenario.joint_offset, scenario.reference.values)).ravel()


def shipped_scenario(name: str) -> Path:
    """Path of a scenario shipped in the package (``reach``)."""
    from importlib.resources import files

    return Path(str(files("aeromanip") / "scenarios" / f"{name}.toml"))


def simulate(scenario: Scenario) -> Result:
    """Run the scenario's closed loop; return a :class:`Result` (raises SimulationError on a failed check)."""
    t0 = time.perf_counter()
    controller = make_controller(
        scenario.model, scenario.reference, scenario.kind, scenario.retraction or "cay", scenario.gains, scenario.targets
    )
    traj = run(controller, initial_state(scenario), scenario.duration, scenario.dt, scenario.control_dt, scenario.tip_frame,
               scenario.actuators, scenario.joint_losses)
    meta = {
        "scenario": str(scenario.path),
        "model": scenario.model_name,
        "controller": scenario.kind,
        "retraction": scenario.retraction,
        "duration_s": scenario.duration,
        "dt_s": scenario.dt,
        "control_dt_s": scenario.control_dt,
        "gains": scenario.gains.as_dict(),
        "joint_friction": scenario.joint_losses,
    }
    if scenario.actuators is not None:
        meta["actuators"] = {"layout": scenario.actuators.layout.name, "time_constant_s": scenario.actuators.time_constant}
    if scenario.branch is not None:
        meta["tip_branch"] = {"c2_sign": scenario.branch[0], "elbow_sign": scenario.branch[1]}
    return Result.from_trajectory(traj, scenario.model.joints, time.perf_counter() - t0, meta)
