"""aeromanip track --video: the flight rendered offscreen by MuJoCo from the description's meshes,
with no display, checked by its pixels."""

from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from aeromanip.cli.main import app
from aeromanip.experiment import shipped_scenario

# example-robot-data's Hextilt meshes, copied unedited beside its URDF in the zoo (see its README)
MESHES = Path(__file__).parents[1] / "data" / "zoo" / "example-robot-data"


def _track_touch(tmp_path, monkeypatch, meshes: bool):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    if meshes:
        monkeypatch.setenv("AEROMANIP_MESH_PATH", str(MESHES))
    else:
        monkeypatch.delenv("AEROMANIP_MESH_PATH", raising=False)
    short = tmp_path / "touch.toml"  # the shipped touch scenario, cut to 0.4 s
    short.write_text(shipped_scenario("touch").read_text().replace("duration = 5.0", "duration = 0.4"))
    assert "duration = 0.4" in short.read_text()
    out = tmp_path / ("meshes" if meshes else "sticks")
    res = CliRunner().invoke(app, ["track", str(short), "--out", str(out), "--video"])
    assert res.exit_code == 0, res.output
    return out, res.output


def _frames(path) -> list:
    return [f for f in imageio.get_reader(str(path), format="FFMPEG")]  # not list(): its length is inf


@pytest.fixture(scope="module")
def videos(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    try:
        tmp = tmp_path_factory.mktemp("video")
        return {m: _track_touch(tmp, mp, m) for m in (True, False)}
    finally:
        mp.undo()


def test_the_video_has_a_frame_per_thirtieth_of_a_second(videos):
    out, _ = videos[True]
    frames = _frames(out / "flight.mp4")
    assert len(frames) == 13 and frames[0].shape == (480, 640, 3)  # 0.4 s at 30 frames per second, both ends
    gif = Image.open(out / "flight.gif")
    assert gif.n_frames == 5 and gif.size == (320, 240)  # every third frame, half size


def test_frames_show_the_hextilts_meshes(videos):
    (with_meshes, _), (without, note) = videos[True], videos[False]
    assert "7 mesh file(s) not found or not readable" in note and "AEROMANIP_MESH_PATH" in note
    a, b = _frames(with_meshes / "flight.mp4")[0], _frames(without / "flight.mp4")[0]
    dark_a, dark_b = (np.asarray(f, float).mean(axis=2) < 90 for f in (a, b))
    # the same camera both times: the hexarotor's frame, arms and motors fill thousands of pixels
    # (over 0.5 % of the image) where the sticks that stand in for them leave the floor and sky
    assert (dark_a & ~dark_b).sum() > 0.005 * a.size / 3, ((dark_a & ~dark_b).sum(), dark_b.sum())
    rows, cols = np.nonzero(dark_a)
    # the camera follows the CoM: the vehicle is drawn about the image centre
    assert abs(np.median(rows) - 240) < 80 and abs(np.median(cols) - 320) < 80
