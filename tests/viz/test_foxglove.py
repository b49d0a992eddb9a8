"""`aeromanip track --mcap`: the MCAP log read back with the mcap library, channel by channel equal
to trajectory.csv; link frames against the model's frame poses at the recorded joints."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from typer.testing import CliRunner

import aeromanip
from aeromanip.cli.main import app

ROOT = Path(__file__).parents[2]


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return {c: np.array([float(r[i]) for r in rows[1:]]) for i, c in enumerate(rows[0])}


def read_mcap(path):
    """{topic: (schema name, schema encoding, message encoding, [(log_time, message)])}."""
    out = {}
    with open(path, "rb") as fh:
        for schema, channel, message in make_reader(fh).iter_messages():
            entry = out.setdefault(channel.topic, (schema.name, schema.encoding, channel.message_encoding, []))
            entry[3].append((message.log_time, json.loads(message.data)))
    return out


def as_floats(values):
    return np.array([np.nan if v is None else v for v in values], float)


@pytest.fixture(scope="module")
def tracked(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mcap")
    text = (ROOT / "examples" / "track.toml").read_text().replace("duration = 4.0", "duration = 0.3")
    scenario = folder / "track.toml"
    scenario.write_text(text + "\n[actuators]\ntime_constant = 0.02\n")
    res = CliRunner().invoke(app, ["track", str(scenario), "--out", str(folder / "out"), "--mcap"])
    assert res.exit_code == 0, res.output
    model = aeromanip.build(aeromanip.load_scenario(scenario)).model
    return model, read_csv(folder / "out" / "trajectory.csv"), read_mcap(folder / "out" / "trajectory.mcap")


def test_channels_and_schemas(tracked):
    _, data, log = tracked
    assert {t: v[:3] for t, v in log.items()} == {
        "/tf": ("foxglove.FrameTransforms", "jsonschema", "json"),
        "/com": ("foxglove.PoseInFrame", "jsonschema", "json"),
        "/com_ref": ("foxglove.PoseInFrame", "jsonschema", "json"),
        "/tip": ("foxglove.PoseInFrame", "jsonschema", "json"),  # the preset's tip frame; no tip reference here
        "/rotors": ("aeromanip.RotorCommands", "jsonschema", "json"),
        "/lyapunov": ("aeromanip.Lyapunov", "jsonschema", "json"),
        "/trajectory": ("aeromanip.Sample", "jsonschema", "json"),
    }
    for topic, (*_, messages) in log.items():
        times = np.array([t for t, _ in messages])
        np.testing.assert_array_equal(times, np.round(data["t"] * 1e9).astype(np.int64), err_msg=topic)
        for t, msg in messages:
            stamp = msg.get("timestamp") or (msg.get("transforms") or [{}])[0].get("timestamp")
            if stamp is not None:
                assert stamp["sec"] * 1_000_000_000 + stamp["nsec"] == t


def test_every_channel_equals_the_csv(tracked):
    model, data, log = tracked
    rows = [m for _, m in log["/trajectory"][3]]
    assert list(rows[0]) == list(data)  # every column, in the CSV's order
    for c in data:
        np.testing.assert_array_equal(as_floats([r[c] for r in rows]), data[c], err_msg=c)
    for topic in ("com", "com_ref", "tip"):
        msgs = [m for _, m in log[f"/{topic}"][3]]
        assert {m["frame_id"] for m in msgs} == {"world"}
        for a in "xyz":
            np.testing.assert_array_equal([m["pose"]["position"][a] for m in msgs], data[f"{topic}_{a}"])
    rotors = [m for _, m in log["/rotors"][3]]
    assert rotors[0]["names"] == [f"w_{i}" for i in range(1, 7)] and rotors[0]["unit"] == "rotor speed [rad/s]"
    for i, name in enumerate(rotors[0]["names"]):
        np.testing.assert_array_equal([m["values"][i] for m in rotors], data[name])
    lyap = [m for _, m in log["/lyapunov"][3]]
    np.testing.assert_array_equal([m["V"] for m in lyap], data["V"])
    np.testing.assert_array_equal([m["Vdot_design"] for m in lyap], data["Vdot_design"])


def test_frame_transforms_are_the_base_and_every_link(tracked):
    model, data, log = tracked
    base, links = model.description.base, [f for f in model.frame_names if f != model.description.base]
    tfs = [m["transforms"] for _, m in log["/tf"][3]]
    for k, tf in enumerate(tfs):
        assert [(f["parent_frame_id"], f["child_frame_id"]) for f in tf] == [("world", base)] + [(base, n) for n in links]
        np.testing.assert_array_equal([tf[0]["translation"][a] for a in "xyz"], [data[f"p0_{a}"][k] for a in "xyz"])
        np.testing.assert_array_equal([tf[0]["rotation"][a] for a in "wxyz"], [data[f"q{a}"][k] for a in "wxyz"])
        if k % 50:
            continue
        r = [data[f"r_{j}"][k] for j in model.joint_names]
        for f in tf[1:]:
            T = model.frame_pose(f["child_frame_id"], r)
            np.testing.assert_allclose([f["translation"][a] for a in "xyz"], T[:3, 3], atol=1e-15)
            x, y, z, w = (f["rotation"][a] for a in "xyzw")
            R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                          [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                          [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
            np.testing.assert_allclose(R, T[:3, :3], atol=1e-14)
    assert len(links) >= 2


def test_mcap_without_the_library_is_named_before_the_run(monkeypatch, tmp_path):
    import builtins

    real = builtins.__import__

    def no_mcap(name, *args, **kwargs):
        if name == "mcap":
            raise ImportError("no mcap")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_mcap)
    res = CliRunner().invoke(app, ["track", str(ROOT / "examples" / "track.toml"), "--out", str(tmp_path), "--mcap"])
    assert res.exit_code == 2 and "--mcap: needs the mcap library: pip install 'aeromanip[logs]'" in res.output
    assert "building" not in res.output
