"""Vehicle drawings: several 3-D frames along a run (the paper's Fig. 2) and an animation."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

import casadi as ca

from aeromanip.io import atomic_path
from aeromanip.lie import rot_from_quat
from aeromanip.model.names import joint_suffixes
from aeromanip.sim.result import Result


_q = ca.SX.sym("q", 4)
_ROT = ca.Function("rot", [_q], [rot_from_quat(_q)])


def _rot(q):
    return np.array(_ROT(np.asarray(q, float)))


def vehicle_pose(model, result: Result, k: int):
    """(p0, R, r) of the base at sample k, from the recorded CoM, quaternion and joints."""
    d = result.data
    R = _rot([d[c][k] for c in ("qw", "qx", "qy", "qz")])
    r = np.array([d[f"r{s}"][k] for s in joint_suffixes(model.joint_names).values()])
    com = np.array([d[f"com_{a}"][k] for a in "xyz"])
    return com - R @ model.com(r), R, r


def vehicle_lines(model, p0, R, r, color="k", alpha=1.0) -> list:
    """The polylines that draw the vehicle at base pose (p0, R) and joints r, in world coordinates:
    (3 x k points, matplotlib line style) for the base spokes, rotor discs, the arm's links (joint
    to joint) and the base origin."""
    out = []
    rotors = model.rotors
    if rotors is not None:
        ang = np.linspace(0, 2 * np.pi, 40)
        circle = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)])
        for rot in rotors.rotors:
            c = p0 + R @ rot.position
            out.append((np.c_[p0, c], dict(color="0.35", lw=2, alpha=alpha)))
            out.append((p0[:, None] + R @ (np.asarray(rot.position)[:, None] + rot.radius * circle),
                        dict(color="tab:blue", lw=0.8, alpha=alpha)))
    desc = model.description
    for j in desc.joints:
        a = model.frame_pose(j.parent, r)[:3, 3] if j.parent != desc.base else np.zeros(3)
        b = model.frame_pose(j.child, r)[:3, 3]
        out.append((p0[:, None] + R @ np.c_[a, b], dict(color=color, lw=2.5, alpha=alpha, solid_capstyle="round")))
    out.append((p0[:, None], dict(marker="o", linestyle="", color=color, ms=4, alpha=alpha)))
    return out


def draw_vehicle(ax, model, p0, R, r, color="k", alpha=1.0):
    """Draw the vehicle's lines (:func:`vehicle_lines`) on 3-D axes ``ax``; returns the artists."""
    return [ax.plot(*pts, **style)[0] for pts, style in vehicle_lines(model, p0, R, r, color, alpha)]


def _setup(ax, result: Result):
    d = result.data
    pts = [np.c_[d["com_x"], d["com_y"], d["com_z"]]]
    if "tip_x" in d:
        pts.append(np.c_[d["tip_x"], d["tip_y"], d["tip_z"]])
    P = np.vstack(pts)
    lo, hi = P.min(0) - 0.45, P.max(0) + 0.45
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo)  # to scale
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.view_init(elev=14, azim=-72)


def _paths(ax, result: Result):
    d = result.data
    ax.plot(d["com_ref_x"], d["com_ref_y"], d["com_ref_z"], "--", color="tab:green", lw=1, label="desired CoM path")
    ax.plot(d["com_x"], d["com_y"], d["com_z"], color="tab:green", lw=1.5, alpha=0.6, label="CoM")
    if "tip_ref_x" in d:
        ax.plot(d["tip_ref_x"], d["tip_ref_y"], d["tip_ref_z"], "--", color="tab:red", lw=1.2, label="desired tip path")
    if "tip_x" in d:
        ax.plot(d["tip_x"], d["tip_y"], d["tip_z"], color="tab:red", lw=1.5, alpha=0.6, label="tip")


def _frames_by_arclength(result: Result, count: int) -> np.ndarray:
    """Sample indices evenly spaced along the distance travelled by CoM and tip, so that frames
    spread over the motion rather than over time spent hovering."""
    d = result.data
    P = np.c_[d["com_x"], d["com_y"], d["com_z"]]
    step = np.linalg.norm(np.diff(P, axis=0), axis=1)
    if "tip_x" in d:
        T = np.c_[d["tip_x"], d["tip_y"], d["tip_z"]]
        step = step + np.linalg.norm(np.diff(T, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(step)]
    if s[-1] <= 0:
        return np.linspace(0, len(s) - 1, count).astype(int)
    return np.unique(np.searchsorted(s, np.linspace(0, s[-1], count)).clip(0, len(s) - 1))


def write_frames(model, result: Result, path, count: int = 7, title: str = "") -> None:
    """Fig. 2: ``count`` vehicle frames along the run, with the desired and actual paths."""
    fig = plt.figure(figsize=(10, 6.5), constrained_layout=True)
    ax = fig.add_subplot(projection="3d")
    _setup(ax, result)
    _paths(ax, result)
    ks = _frames_by_arclength(result, count)
    for i, k in enumerate(ks):
        p0, R, r = vehicle_pose(model, result, k)
        draw_vehicle(ax, model, p0, R, r, alpha=0.35 + 0.65 * i / max(1, count - 1))
        ax.text(*(p0 + np.array([0, 0, 0.12])), f"{result.data['t'][k]:.2f} s", fontsize=7, ha="center")
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)


def write_animation(model, result: Result, path, fps: int = 12, seconds_per_second: float = 1.0, progress=None) -> None:
    """Animated GIF of the run in real time (``seconds_per_second`` = 1), drawn to scale.

    The axes, paths and legend do not move: they are drawn once, and each frame restores that
    image and draws the vehicle and the time on it (a full 3-D redraw per frame took most of
    ``aeromanip reach``'s time)."""
    from PIL import Image

    d = result.data
    t = d["t"]
    times = np.arange(t[0], t[-1] + 1e-12, seconds_per_second / fps)
    ks = np.searchsorted(t, times).clip(0, len(t) - 1)
    fig = plt.figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot(projection="3d")
    _setup(ax, result)
    _paths(ax, result)
    ax.legend(loc="upper left", fontsize=7)
    label = ax.text2D(0.02, 0.02, "", transform=ax.transAxes, animated=True)
    canvas = fig.canvas
    canvas.draw()  # the still part, and the projection the vehicle's lines use
    background = canvas.copy_from_bbox(fig.bbox)
    frames, drawn = [], []
    for i, k in enumerate(ks):
        canvas.restore_region(background)
        p0, R, r = vehicle_pose(model, result, k)
        if drawn:  # the same lines, moved
            for line, (pts, _) in zip(drawn, vehicle_lines(model, p0, R, r)):
                line.set_data_3d(*pts)
        else:
            drawn = draw_vehicle(ax, model, p0, R, r)
        label.set_text(f"t = {t[k]:.2f} s")
        for a in [*drawn, label]:
            ax.draw_artist(a)
        # opaque: RGB quantizes to the GIF's palette better than RGBA (as matplotlib's PillowWriter does)
        frames.append(Image.frombuffer("RGBA", canvas.get_width_height(), bytes(canvas.buffer_rgba()), "raw", "RGBA", 0, 1)
                      .convert("RGB"))
        if progress:
            progress(i + 1, len(ks))
    with atomic_path(path) as tmp:
        frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:], duration=int(1000 / fps), loop=0)
    plt.close(fig)


def reach_clearance(model, result: Result) -> float:
    """Final horizontal distance of the tip beyond the propeller discs, along the base-to-tip direction, m."""
    k = len(result.data["t"]) - 1
    p0, R, r = vehicle_pose(model, result, k)
    tip = np.array([result.data[f"tip_{a}"][k] for a in "xyz"])
    d_world = (tip - p0) * np.array([1.0, 1.0, 0.0])
    dist = np.linalg.norm(d_world)
    direction = R.T @ (d_world / dist)  # in base coordinates
    extent = model.rotors.outer_extent(direction / max(np.linalg.norm(direction[:2]), 1e-12)) if model.rotors else 0.0
    return float(dist - extent)
