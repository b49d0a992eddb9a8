"""A video of a run, rendered offscreen by MuJoCo from the description's own geometry.

Each link that has visual geometry (the description's primitives and meshes, found as
:func:`aeromanip.viz.geometry.find_mesh` resolves them) is a mocap body of a scene compiled once;
links without any are drawn as sticks joint to joint, as on the replay page, and so are the
rotor spokes, with the propeller discs. Every frame puts the bodies at the recorded base pose
and joints and adds the CoM's and the tip's reference paths (dashed by their samples), the CoM
and its reference and the tip target as markers. The camera follows the CoM at a distance set by
the vehicle's size. MuJoCo renders without a display through EGL (or OSMesa), its usual headless
backends, unless ``MUJOCO_GL`` names another. Frames go to an MP4 (H.264 through
``imageio-ffmpeg``, the ``video`` extra) and to a GIF at a third of the frame rate.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

from aeromanip.io import atomic_paths
from aeromanip.sim.result import Result
from aeromanip.viz.frames import vehicle_pose
from aeromanip.viz.geometry import rotor_discs, sticks, visual_parts

FPS = 30  # video frames per second of run time
GIF_EVERY = 3  # every third video frame goes to the GIF
_GREY = (0.55, 0.59, 0.65, 1.0)
_COM, _TIP, _STICK = (0.17, 0.63, 0.17, 1.0), (0.84, 0.15, 0.16, 1.0), (0.2, 0.2, 0.2, 1.0)
_MAX_MARKS = 4000  # scene geoms left for sticks, paths and markers


class VideoError(RuntimeError):
    """No offscreen OpenGL context could be made, or the video could not be written."""


def _gl_context(width: int, height: int):
    """An OpenGL context for offscreen rendering: MuJoCo's for ``MUJOCO_GL`` if set, else EGL,
    else OSMesa (no display needed for either)."""
    choice = os.environ.get("MUJOCO_GL", "").lower()
    tried = []
    for backend in ([choice] if choice else ["egl", "osmesa"]):
        try:
            if backend == "egl":
                from mujoco.egl import GLContext
            elif backend == "osmesa":
                from mujoco.osmesa import GLContext
            else:
                from mujoco.glfw import GLContext
            ctx = GLContext(width, height)
            ctx.make_current()
            return ctx
        except Exception as e:  # the backends fail with ImportError, RuntimeError, EGL errors, ...
            tried.append(f"{backend}: {e}")
    raise VideoError("no OpenGL context for offscreen rendering (" + "; ".join(tried) + "); on Debian install "
                     "libegl1 and libgl1-mesa-dri (EGL) or libosmesa6, or set MUJOCO_GL")


def scene_spec(model, parts: list[dict], width: int, height: int) -> tuple[mujoco.MjSpec, list[str]]:
    """The MuJoCo scene: a floor, a light, and one mocap body per link that carries ``parts``
    (meshes in the link's frame, m), in the order of the returned link names."""
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth, spec.visual.global_.offheight = width, height
    spec.visual.quality.shadowsize = 0
    spec.visual.quality.offsamples = 0
    spec.visual.headlight.ambient, spec.visual.headlight.diffuse = [0.3, 0.3, 0.3], [0.5, 0.5, 0.5]
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.62, 0.74, 0.88], rgb2=[1.0, 1.0, 1.0], width=256, height=1536)
    grid = spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                            rgb1=[0.86, 0.87, 0.88], rgb2=[0.72, 0.75, 0.78], width=256, height=256)
    floor = spec.add_material(name="floor", texrepeat=[1, 1], texuniform=True)
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = grid.name
    spec.worldbody.add_light(pos=[0, 0, 6], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=True)
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], material="floor", pos=[0, 0, 0])
    links = sorted({p["link"] for p in parts})
    for i, link in enumerate(links):
        body = spec.worldbody.add_body(name=f"link{i}", mocap=True)
        for j, p in enumerate(q for q in parts if q["link"] == link):
            mesh = spec.add_mesh(name=f"mesh{i}_{j}", uservert=p["vertices"].ravel().tolist(),
                                 userface=np.asarray(p["faces"]).ravel().tolist())
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name, rgba=list(p["rgba"] or _GREY),
                          contype=0, conaffinity=0)
    return spec, links


def _add(scene, kind, size, pos, rgba, mat=np.eye(3)) -> None:
    if scene.ngeom < scene.maxgeom:
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], kind, np.asarray(size, float), np.asarray(pos, float),
                            np.asarray(mat, float).ravel(), np.asarray(rgba, np.float32))
        scene.ngeom += 1


def _segment(scene, a, b, width: float, rgba) -> None:
    if scene.ngeom < scene.maxgeom and np.linalg.norm(np.subtract(b, a)) > 1e-9:
        g = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                            np.asarray(rgba, np.float32))
        mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, width, np.asarray(a, float), np.asarray(b, float))
        scene.ngeom += 1


def _reach(model) -> float:
    """How far the vehicle reaches from its base origin at r = 0 (link origins, rotors), m, at least 0.3."""
    r0 = np.zeros(model.n)
    points = [model.frame_pose(link, r0)[:3, 3] for link in model.description.bodies]
    points += [np.asarray(rotor.position) for rotor in (model.rotors.rotors if model.rotors is not None else ())]
    return max([float(np.linalg.norm(p)) for p in points] + [0.3])


def _points(d, name: str) -> np.ndarray | None:
    return np.c_[d[f"{name}_x"], d[f"{name}_y"], d[f"{name}_z"]] if f"{name}_x" in d else None


def render_frames(model, result: Result, fps: float = FPS, width: int = 640, height: int = 480,
                  distance: float | None = None, parts: list[dict] | None = None):
    """Yield the frames (height x width x 3 RGB, uint8) of the run at ``fps`` per second of run
    time, seen from ``distance`` (m) off the CoM (default six times the vehicle's reach from its
    base origin: link origins and rotors); ``parts``: the visuals as meshes, default ``visual_parts(model)[0]``."""
    parts = list(visual_parts(model)[0] if parts is None else parts)
    ends = sticks(model, {p["link"] for p in parts})
    parts += rotor_discs(model)
    spec, links = scene_spec(model, parts, width, height)
    ctx = _gl_context(width, height)
    try:
        m = spec.compile()
        data = mujoco.MjData(m)
        con = mujoco.MjrContext(m, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, con)
        scene = mujoco.MjvScene(m, maxgeom=m.ngeom + _MAX_MARKS)
        opt, pert, cam = mujoco.MjvOption(), mujoco.MjvPerturb(), mujoco.MjvCamera()
        size = _reach(model)
        cam.distance, cam.azimuth, cam.elevation = distance or 6.0 * size, 135.0, -22.0
        d = result.data
        t = d["t"]
        times = np.arange(t[0], t[-1] + 1e-9, 1.0 / fps)
        ks = np.searchsorted(t, times - 1e-9).clip(0, len(t) - 1)
        com, com_ref, tip, tip_ref = (_points(d, n) for n in ("com", "com_ref", "tip", "tip_ref"))
        paths = [(p[:: max(1, len(p) // 150)], c) for p, c in ((com_ref, _COM), (tip_ref, _TIP)) if p is not None]
        rgb = np.empty((height, width, 3), np.uint8)
        viewport = mujoco.MjrRect(0, 0, width, height)
        for k in ks:
            p0, R, r = vehicle_pose(model, result, k)
            world = {}
            for link in sorted(set(links) | {link for link, _ in ends}):
                T = model.frame_pose(link, r)
                world[link] = (R @ T[:3, :3], p0 + R @ T[:3, 3])
            for i, link in enumerate(links):
                quat = np.empty(4)
                mujoco.mju_mat2Quat(quat, world[link][0].ravel())
                data.mocap_pos[i], data.mocap_quat[i] = world[link][1], quat
            mujoco.mj_forward(m, data)
            cam.lookat[:] = com[k]
            mujoco.mjv_updateScene(m, data, opt, pert, cam, mujoco.mjtCatBit.mjCAT_ALL, scene)
            for (la, qa), (lb, qb) in zip(ends[::2], ends[1::2]):
                _segment(scene, world[la][0] @ qa + world[la][1], world[lb][0] @ qb + world[lb][1], 0.006, _STICK)
            for path, color in paths:
                for a, b in zip(path[:-1:2], path[1::2]):  # dashed: every other sample pair
                    _segment(scene, a, b, 0.004, color[:3] + (0.6,))
            sphere = mujoco.mjtGeom.mjGEOM_SPHERE
            _add(scene, sphere, [0.025] * 3, com[k], _COM)
            if com_ref is not None:
                _add(scene, sphere, [0.018] * 3, com_ref[k], _COM[:3] + (0.4,))
            if tip_ref is not None:
                _add(scene, sphere, [0.02] * 3, tip_ref[k], _TIP[:3] + (0.5,))
            mujoco.mjr_render(viewport, scene, con)
            mujoco.mjr_readPixels(rgb, None, viewport, con)
            yield np.flipud(rgb).copy()
    finally:
        ctx.free()


def write_video(model, result: Result, mp4: Path, gif: Path | None = None, fps: float = FPS,
                width: int = 640, height: int = 480) -> list[str]:
    """Render the run (:func:`render_frames`) to ``mp4`` (H.264, ``fps`` frames per second of run
    time) and optionally ``gif`` (every third frame, half size), each written whole or not at
    all; return the mesh files that were not found or not readable (their links drawn as sticks)."""
    try:
        import imageio.v2 as imageio
    except ImportError:
        raise VideoError("writing a video needs imageio and imageio-ffmpeg: pip install 'aeromanip[video]'") from None
    from PIL import Image

    parts, skipped = visual_parts(model)
    targets = [Path(mp4)] + ([Path(gif)] if gif is not None else [])
    with atomic_paths(*targets) as tmp:
        gif_frames = []
        try:
            writer = imageio.get_writer(str(tmp[0]), format="FFMPEG", fps=fps, codec="libx264", quality=7,
                                        macro_block_size=16, pixelformat="yuv420p")
        except Exception as e:  # imageio raises for a missing ffmpeg backend
            raise VideoError(f"{mp4}: cannot write an MP4 ({e}); pip install 'aeromanip[video]'") from None
        with writer:
            for i, frame in enumerate(render_frames(model, result, fps, width, height, parts=parts)):
                writer.append_data(frame)
                if gif is not None and i % GIF_EVERY == 0:
                    gif_frames.append(Image.fromarray(frame).resize((width // 2, height // 2), Image.LANCZOS))
        if gif is not None:
            gif_frames[0].save(tmp[1], format="GIF", save_all=True, append_images=gif_frames[1:],
                               duration=round(1000 * GIF_EVERY / fps), loop=0)
    return skipped
