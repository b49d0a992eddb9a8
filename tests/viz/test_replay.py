"""The 3-D replay page: STL meshes, sticks where a mesh is missing, a self-contained file that
holds the run, and, in headless Chromium, a page that loads without console errors or requests
for anything outside the file and shows the vehicle in different places at different times."""

from __future__ import annotations

import dataclasses
import io
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import aeromanip
import aeromanip.experiment
from aeromanip.sim.result import Result
from aeromanip.viz.geometry import read_stl
from aeromanip.viz.replay import replay_data, write_replay

from chromium_cdp import CHROMIUM, Browser

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "replay"
CUBE_URDF = DATA / "urdf" / "cube_arm.urdf"


@pytest.fixture(scope="module")
def track():
    """The README's track scenario, cut to 1 s: (model, result)."""
    sc = dataclasses.replace(aeromanip.load_scenario(ROOT / "examples" / "track.toml"), duration=1.0)
    exp = aeromanip.build(sc)
    return exp.model, exp.run()


@pytest.fixture(scope="module")
def reach():
    """The paper's reach manoeuvre (the shipped scenario): (model, result)."""
    exp = aeromanip.build(aeromanip.load_scenario(aeromanip.experiment.shipped_scenario("reach")))
    return exp.model, exp.run()


def flight(model, seconds=1.0, samples=201) -> Result:
    """A synthetic run: the CoM 1 m along x and 0.3 m up, the base yawing by 1 rad, the joints
    swinging by 0.8 rad."""
    t = np.linspace(0, seconds, samples)
    s = t / seconds
    data = {"t": t, "com_x": s, "com_y": 0 * s, "com_z": 0.3 * s, "qw": np.cos(s / 2), "qx": 0 * s, "qy": 0 * s,
            "qz": np.sin(s / 2)}
    for a in "xyz":
        data[f"com_ref_{a}"] = data[f"com_{a}"] + 0.01
    for j in model.joint_names:
        data[f"r_{j}"] = 0.8 * s
    return Result(list(data), data, {})


def test_stl_ascii_and_binary_agree():
    (va, fa), (vb, fb) = read_stl(DATA / "meshes" / "cube_ascii.stl"), read_stl(DATA / "meshes" / "cube.stl")
    np.testing.assert_array_equal(va, vb)
    np.testing.assert_array_equal(fa, fb)
    assert va.shape == (8, 3) and fa.shape == (12, 3)


def test_missing_mesh_falls_back_to_sticks(tmp_path):
    text = CUBE_URDF.read_text().replace("package://replay/meshes/cube.stl", "gone.stl").replace("../meshes/", "")
    (tmp_path / "robot.urdf").write_text(text)
    (tmp_path / "cube_ascii.stl").write_bytes((DATA / "meshes" / "cube_ascii.stl").read_bytes())
    model = aeromanip.load_urdf(tmp_path / "robot.urdf")
    d = replay_data(model, flight(model))
    assert d["skipped"] == [str(tmp_path / "gone.stl")]
    # the body's joint to the arm is now a stick (the arm, drawn, has none to the tool)
    assert len(d["sticks"][0]) == 2 and len(d["meshes"]) == 2


def test_a_broken_mesh_falls_back_to_sticks_like_a_missing_one(tmp_path):
    text = CUBE_URDF.read_text().replace("package://replay/meshes/cube.stl", "broken.stl").replace("../meshes/", "")
    (tmp_path / "robot.urdf").write_text(text)
    (tmp_path / "cube_ascii.stl").write_bytes((DATA / "meshes" / "cube_ascii.stl").read_bytes())
    (tmp_path / "broken.stl").write_text("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0\n")
    with pytest.raises(ValueError, match=r"broken.stl: not an STL file"):
        read_stl(tmp_path / "broken.stl")
    model = aeromanip.load_urdf(tmp_path / "robot.urdf")
    assert replay_data(model, flight(model))["skipped"] == [str(tmp_path / "broken.stl")]


def page_data(path) -> dict:
    text = path.read_text(encoding="utf-8")
    return json.loads(re.search(r'<script type="application/json" id="replay-data">(.*?)</script>', text, re.S)
                      .group(1).replace("<\\/", "</"))


def test_the_reach_manoeuvres_page_holds_its_tip_paths(tmp_path, reach):
    model, result = reach
    path = tmp_path / "replay.html"
    write_replay(model, result, path, title="reach")
    data = page_data(path)
    assert {"tip", "desired tip"} <= {p["name"] for p in data["paths"]} and not data["skipped"]


def test_page_is_self_contained_and_holds_the_run(tmp_path, track):
    model, result = track
    path = tmp_path / "replay.html"
    write_replay(model, result, path, title="track <1 s>")
    text = path.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]*\ssrc\s*=|<link[^>]*\shref\s*=|@import|<iframe|<img", text, re.I)
    assert "<title>track &lt;1 s&gt;</title>" in text
    d = page_data(path)
    paths = {p["name"]: p for p in d["paths"]}
    assert set(paths) == {"CoM", "desired CoM", "tip"}  # the track scenario does not track the tip
    np.testing.assert_allclose(paths["CoM"]["x"], result.data["com_x"], atol=1e-5)
    np.testing.assert_allclose(paths["desired CoM"]["z"], result.data["com_ref_z"], atol=1e-5)
    assert d["t"][0] == 0 and d["t"][-1] == pytest.approx(1.0) and len(d["t"]) == 51  # 50 frames per second
    # hub, two arm cylinders, tip ball, six rotor discs
    assert len(d["meshes"]) == 10 and len(d["poses"][0]) == len(d["t"])
    assert [tmp.name for tmp in tmp_path.iterdir()] == ["replay.html"]  # written whole, no temporary left


def differing(a: bytes, b: bytes, top: int) -> float:
    """Fraction of the pixels below row ``top`` (the plot, not the controls) that differ between
    two PNG screenshots, by more than 24 in some channel."""
    x, y = (np.asarray(Image.open(io.BytesIO(p)).convert("RGB"), int)[top:] for p in (a, b))
    return float((np.abs(x - y).max(axis=2) > 24).mean())


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if CHROMIUM is None:
        reason = "headless Chromium not found (Debian package chromium; .ci/run installs it)"
        if os.environ.get("CI"):  # where .ci/run installed it, a missing browser is a failure
            pytest.fail(reason)
        pytest.skip(reason)
    b = Browser(tmp_path_factory.mktemp("chromium-profile"))
    yield b
    b.close()


DRAWN = "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"  # after WebGL has painted


def still(model) -> Result:
    """:func:`flight` with the vehicle held where it starts."""
    result = flight(model)
    for c, v in result.data.items():
        if c != "t":
            v[:] = v[0]
    return result


@pytest.mark.parametrize("vehicle", ["hexrotor", "reach", "cube_arm", "still"])
def test_page_in_chromium_moves_the_vehicle(tmp_path, browser, track, reach, vehicle):
    if vehicle in ("hexrotor", "reach"):
        model, result = track if vehicle == "hexrotor" else reach
    else:
        model = aeromanip.load_urdf(CUBE_URDF)
        result = flight(model) if vehicle == "cube_arm" else still(model)
    path = tmp_path / "replay.html"
    write_replay(model, result, path, title=vehicle)
    assert not page_data(path)["skipped"]
    end = float(result.data["t"][-1])
    browser.events.clear()
    browser.open(f"{path.as_uri()}#t={end}")  # the address's time is shown once the plot is drawn
    browser.evaluate(f"window.replay.ready.then(() => {DRAWN})")
    at_end = browser.screenshot()
    browser.evaluate(f"window.replay.setTime(0).then(() => {DRAWN})")
    at_start = browser.screenshot()
    browser.evaluate(f"window.replay.setTime({end}).then(() => {DRAWN})")
    again = browser.screenshot()
    assert browser.errors() == []
    assert {u.split(":")[0] for u in browser.requested()} <= {"file", "data", "blob"}
    assert browser.evaluate("document.getElementById('time').textContent") == f"t = {end:.3f} s"
    top = browser.evaluate("Math.ceil(document.getElementById('plot').getBoundingClientRect().top)")
    assert differing(at_end, again, top) < 0.001  # the same time draws the same picture
    if vehicle == "still":  # the check below cannot pass on a vehicle that stays put
        assert differing(at_start, at_end, top) < 0.001
    else:
        # three times the bound on redrawing one time (above); the reach manoeuvre's 2 m flight
        # draws the vehicle small (0.7 % of the pixels move), the others 2-3 %
        assert differing(at_start, at_end, top) > 0.003, "the vehicle is drawn in the same place at 0 s and at the end"
