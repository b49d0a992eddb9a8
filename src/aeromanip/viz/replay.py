"""Interactive 3-D replay of a run in the browser: one self-contained HTML file.

The page is drawn by plotly.js, inlined from the ``plotly`` wheel (which ships it), so it opens
offline and needs no server. It shows the vehicle with its own visual geometry (the
description's primitives and STL meshes; links without any as sticks joint to joint, as in
:mod:`aeromanip.viz.frames`), the rotor discs on their spokes, the CoM and tip paths and their
references, with a time slider and play/pause. ``#t=SECONDS`` in the address shows that time, and
``window.replay.setTime(seconds)`` sets it from script (it returns a promise of the redraw).
"""

from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np
import plotly.offline

from aeromanip.io import atomic_path
from aeromanip.sim.result import Result
from aeromanip.viz.frames import vehicle_pose
from aeromanip.viz.geometry import rotor_discs, sticks, visual_parts

FPS = 50  # replay frames per second of run time


def _color(rgba) -> tuple[str, float]:
    if rgba is None:
        return _GREY, 1.0
    r, g, b, a = rgba
    return f"rgb({round(255 * r)},{round(255 * g)},{round(255 * b)})", float(a)


_GREY = "rgb(140,150,165)"


def _r5(a) -> list:
    """Rounded to 10 µm (or 1e-5 of any other unit): the page's precision."""
    return np.round(np.asarray(a, float), 5).tolist()


def replay_data(model, result: Result, fps: float = FPS) -> dict:
    """What the page draws: the replay's times (s, at ``fps`` frames per second of run time), the
    meshes in link frames, each link's world pose per frame (rotation row-major, then position, m),
    the stick segments and the current CoM and tip per frame (world, m), and the paths."""
    d = result.data
    t = d["t"]
    times = np.linspace(t[0], t[-1], max(2, int(round((t[-1] - t[0]) * fps)) + 1))
    ks = np.unique(np.searchsorted(t, times - 1e-9).clip(0, len(t) - 1))
    parts, skipped = visual_parts(model)
    ends = sticks(model, {p["link"] for p in parts})
    parts += rotor_discs(model)
    for p in parts:
        p["color"], p["opacity"] = _color(p.pop("rgba"))
    links = sorted({p["link"] for p in parts} | {link for link, _ in ends})
    poses = {link: [] for link in links}
    stick_xyz = []
    for k in ks:
        p0, R, r = vehicle_pose(model, result, k)
        world = {}
        for link in links:
            T = model.frame_pose(link, r)
            world[link] = (R @ T[:3, :3], p0 + R @ T[:3, 3])
            poses[link].append(np.r_[world[link][0].ravel(), world[link][1]])
        stick_xyz.append(np.array([world[link][0] @ q + world[link][1] for link, q in ends]).reshape(-1, 3))
    paths = [("CoM", "com", "rgb(44,160,44)", "solid"), ("desired CoM", "com_ref", "rgb(44,160,44)", "dash"),
             ("tip", "tip", "rgb(214,39,40)", "solid"), ("desired tip", "tip_ref", "rgb(214,39,40)", "dash")]
    marks = [name for name in ("com", "tip") if f"{name}_x" in d]
    return {
        "t": _r5(t[ks]),
        "meshes": [dict(link=links.index(p["link"]), x=_r5(p["vertices"][:, 0]), y=_r5(p["vertices"][:, 1]),
                        z=_r5(p["vertices"][:, 2]), i=p["faces"][:, 0].tolist(), j=p["faces"][:, 1].tolist(),
                        k=p["faces"][:, 2].tolist(), color=p["color"], opacity=p["opacity"]) for p in parts],
        "poses": [_r5(poses[link]) for link in links],
        "sticks": [_r5(s) for s in stick_xyz],
        "marks": [_r5(_points(d, m)[ks]) for m in marks],
        "paths": [dict(name=name, x=_r5(d[f"{c}_x"]), y=_r5(d[f"{c}_y"]), z=_r5(d[f"{c}_z"]), color=color, dash=dash)
                  for name, c, color, dash in paths if f"{c}_x" in d],
        "bounds": _bounds(parts, poses, stick_xyz, d),
        "skipped": skipped,
    }


def _points(d, name: str) -> np.ndarray:
    """Recorded point ``name`` (``com``, ``tip``, ...) over the run, samples x 3."""
    return np.c_[d[f"{name}_x"], d[f"{name}_y"], d[f"{name}_z"]]


def _bounds(parts, poses, stick_xyz, d) -> list[list[float]]:
    """World box (m) holding the paths and the vehicle at every frame, with a margin, for a
    fixed view."""
    pts = [np.vstack(stick_xyz)] if stick_xyz and stick_xyz[0].size else []
    pts += [_points(d, c) for c in ("com", "com_ref", "tip", "tip_ref") if f"{c}_x" in d]
    for p in parts:  # the link's origin over the run, widened by the part's reach from it
        origin = np.array(poses[p["link"]])[:, 9:]
        reach = np.linalg.norm(p["vertices"], axis=1).max()
        pts += [origin - reach, origin + reach]
    P = np.vstack(pts)
    lo, hi = P.min(0), P.max(0)
    margin = 0.05 * max(hi - lo) + 0.05
    return [_r5(lo - margin), _r5(hi + margin)]


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; margin: 0; }}
#plot {{ width: 100vw; height: calc(100vh - 3.2em); }}
#bar {{ display: flex; align-items: center; gap: 0.8em; padding: 0.5em 1em; height: 2.2em; }}
#slider {{ flex: 1; }}
#time {{ font-variant-numeric: tabular-nums; min-width: 6.5em; }}
#note {{ color: #a40; font-size: 0.8em; }}
</style>
<script>{plotly}</script>
</head><body>
<div id="bar"><button id="play" type="button">Play</button><input id="slider" type="range" min="0" value="0">
<span id="time"></span><strong>{title}</strong><span id="note"></span></div>
<div id="plot"></div>
<script type="application/json" id="replay-data">{data}</script>
<script>{script}</script>
</body></html>
"""

_SCRIPT = r"""
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("replay-data").textContent);
  const gd = document.getElementById("plot"), slider = document.getElementById("slider");
  const button = document.getElementById("play"), label = document.getElementById("time");
  const n = D.t.length, nm = D.meshes.length, moving = [];
  if (D.skipped.length) {  // the count here, the files on hover
    const note = document.getElementById("note");
    note.textContent = D.skipped.length + " mesh file(s) missing, unreadable or not STL, not drawn";
    note.title = D.skipped.join("\n");
  }
  slider.max = n - 1;

  function transform(pose, xs, ys, zs) {  // world coordinates of link-frame points
    const x = new Array(xs.length), y = new Array(xs.length), z = new Array(xs.length);
    for (let i = 0; i < xs.length; i++) {
      x[i] = pose[0] * xs[i] + pose[1] * ys[i] + pose[2] * zs[i] + pose[9];
      y[i] = pose[3] * xs[i] + pose[4] * ys[i] + pose[5] * zs[i] + pose[10];
      z[i] = pose[6] * xs[i] + pose[7] * ys[i] + pose[8] * zs[i] + pose[11];
    }
    return [x, y, z];
  }
  function segments(points) {  // pairs of points as one polyline broken by nulls
    const out = [[], [], []];
    for (let i = 0; i < points.length; i += 2)
      for (let a = 0; a < 3; a++) out[a].push(points[i][a], points[i + 1][a], null);
    return out;
  }
  function frame(k) {  // x, y, z of every moving trace at frame k, in trace order
    const xyz = D.meshes.map(m => transform(D.poses[m.link][k], m.x, m.y, m.z));
    xyz.push(segments(D.sticks[k]));
    D.marks.forEach(m => xyz.push([[m[k][0]], [m[k][1]], [m[k][2]]]));
    return {x: xyz.map(c => c[0]), y: xyz.map(c => c[1]), z: xyz.map(c => c[2])};
  }

  const f0 = frame(0), traces = [];
  D.meshes.forEach(m => traces.push({type: "mesh3d", i: m.i, j: m.j, k: m.k, color: m.color,
    opacity: m.opacity, flatshading: true, hoverinfo: "skip", showlegend: false,
    lighting: {ambient: 0.55, diffuse: 0.7, specular: 0.2}}));
  traces.push({type: "scatter3d", mode: "lines", name: "links", line: {color: "rgb(40,40,40)", width: 5},
    hoverinfo: "skip", showlegend: false});
  D.marks.forEach((m, i) => traces.push({type: "scatter3d", mode: "markers", hoverinfo: "skip",
    name: i ? "tip now" : "CoM now", marker: {size: 4, color: i ? "rgb(214,39,40)" : "rgb(44,160,44)"}}));
  traces.forEach((tr, i) => { tr.x = f0.x[i]; tr.y = f0.y[i]; tr.z = f0.z[i]; moving.push(i); });
  D.paths.forEach(p => traces.push({type: "scatter3d", mode: "lines", name: p.name, x: p.x, y: p.y, z: p.z,
    line: {color: p.color, width: p.dash === "dash" ? 3 : 4, dash: p.dash}, hoverinfo: "skip"}));

  const [lo, hi] = D.bounds, span = [0, 1, 2].map(a => hi[a] - lo[a]), big = Math.max(...span);
  const axis = (a, name) => ({range: [lo[a], hi[a]], title: {text: name + " [m]"}, autorange: false});
  const el = 14 * Math.PI / 180, az = -72 * Math.PI / 180, r = 1.7;
  const layout = {margin: {l: 0, r: 0, t: 0, b: 0}, uirevision: "replay", legend: {x: 0, y: 1},
    scene: {xaxis: axis(0, "x"), yaxis: axis(1, "y"), zaxis: axis(2, "z"), aspectmode: "manual",
      aspectratio: {x: span[0] / big, y: span[1] / big, z: span[2] / big},
      camera: {eye: {x: r * Math.cos(el) * Math.cos(az), y: r * Math.cos(el) * Math.sin(az), z: r * Math.sin(el)}}}};

  let current = 0, playing = false, wall0 = 0, t0 = 0;
  function show(k) {
    current = k;
    slider.value = k;
    label.textContent = "t = " + D.t[k].toFixed(3) + " s";
    return Plotly.restyle(gd, frame(k), moving);
  }
  function nearest(t) {
    let a = 0, b = n - 1;
    while (b - a > 1) { const m = (a + b) >> 1; if (D.t[m] <= t) a = m; else b = m; }
    return Math.abs(D.t[b] - t) < Math.abs(D.t[a] - t) ? b : a;
  }
  function setTime(t) { return show(nearest(t)); }
  function tick(now) {
    if (!playing) return;
    const k = nearest(t0 + (now - wall0) / 1000);
    if (k !== current) show(k);
    if (k === n - 1) { playing = false; button.textContent = "Play"; } else requestAnimationFrame(tick);
  }
  button.addEventListener("click", () => {
    playing = !playing;
    button.textContent = playing ? "Pause" : "Play";
    if (!playing) return;
    if (current === n - 1) show(0);
    t0 = D.t[current]; wall0 = performance.now();
    requestAnimationFrame(tick);
  });
  slider.addEventListener("input", () => { playing = false; button.textContent = "Play"; show(+slider.value); });
  function fromHash() {
    const m = /(?:^|[#&])t=([-+0-9.eE]+)/.exec(location.hash);
    return m ? setTime(parseFloat(m[1])) : show(current);
  }
  window.addEventListener("hashchange", fromHash);
  window.replay = {setTime: setTime, times: D.t,
    ready: Plotly.newPlot(gd, traces, layout, {displaylogo: false, responsive: true}).then(fromHash)};
})();
"""


def write_replay(model, result: Result, path, title: str = "", fps: float = FPS) -> None:
    """Write the run as one self-contained HTML page (plotly.js inlined; opens offline): the
    vehicle of ``model`` posed from ``result`` at ``fps`` frames per second of run time, its
    rotors, the CoM and tip paths and their references, a time slider and play/pause."""
    data = json.dumps(replay_data(model, result, fps), separators=(",", ":")).replace("</", "<\\/")
    page = _PAGE.format(title=html.escape(title or "aeromanip replay"), plotly=plotly.offline.get_plotlyjs(),
                        data=data, script=_SCRIPT)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(page, encoding="utf-8")
