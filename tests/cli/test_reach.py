"""`aeromanip reach` writes every output and prints the summary."""

import json

from mcap.reader import make_reader
from typer.testing import CliRunner

from aeromanip.cli.main import app


def test_reach_command(tmp_path):
    out = tmp_path / "reach"
    res = CliRunner().invoke(app, ["reach", "--out", str(out), "--controller", "euler"])
    assert res.exit_code == 0, res.output
    for name in ("trajectory.csv", "summary.json", "history.png", "frames.png", "replay.html", "reach.gif"):
        assert (out / name).stat().st_size > 200, name
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[-6:] == ["tip_x", "tip_y", "tip_z", "tip_ref_x", "tip_ref_y", "tip_ref_z"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controller"] == "euler" and summary["final_tip_error_m"] < 1e-3
    assert "peak tilt" in res.output and "beyond the propellers" in res.output


def test_reach_rejects_unknown_options(tmp_path):
    res = CliRunner().invoke(app, ["reach", "--retraction", "quat", "--out", str(tmp_path)])
    assert res.exit_code == 2
    assert "unknown retraction 'quat'" in res.output


def test_reach_through_the_rotors(tmp_path):
    out = tmp_path / "act"
    res = CliRunner().invoke(app, ["reach", "--out", str(out), "--no-gif", "--actuators", "0.02", "--mcap"])
    assert res.exit_code == 0, res.output
    assert "saturated in" in res.output
    rows = [line.split(",") for line in (out / "trajectory.csv").read_text().splitlines()]
    assert [f"w_{i}" for i in range(1, 7)] == rows[0][-6:]
    assert not (out / "reach.gif").exists()
    with open(out / "trajectory.mcap", "rb") as fh:  # the tip and its reference too (tests/viz/test_foxglove.py: the rest)
        tips = {}
        for _, channel, message in make_reader(fh).iter_messages(topics=["/tip", "/tip_ref"]):
            tips.setdefault(channel.topic, []).append([json.loads(message.data)["pose"]["position"][a] for a in "xyz"])
    for topic in ("tip", "tip_ref"):
        columns = [rows[0].index(f"{topic}_{a}") for a in "xyz"]
        assert tips[f"/{topic}"] == [[float(r[i]) for i in columns] for r in rows[1:]]


def test_sweep_command(tmp_path):
    from aeromanip.experiment import shipped_scenario

    out = tmp_path / "sweep"
    text = shipped_scenario("reach").read_text().replace("duration = 4.0", "duration = 1.0")
    sc = tmp_path / "short.toml"
    sc.write_text(text)
    res = CliRunner().invoke(app, ["sweep", str(sc), "--runs", "6", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "6 runs in" in res.output and "6 completed" in res.output
    assert len((out / "sweep.csv").read_text().splitlines()) == 7
    res = CliRunner().invoke(app, ["sweep", str(sc), "--runs", "6", "--out", str(out), "--omega-sigma", "0.2"])
    assert res.exit_code == 0 and "6 completed" in res.output, res.output
    head, *rows = (out / "sweep.csv").read_text().splitlines()
    spins = [[float(r.split(",")[head.split(",").index(f"omega_offset_{a}")]) for a in "xyz"] for r in rows]
    assert len({tuple(s) for s in spins}) == 6 and all(0 < max(map(abs, s)) < 2.0 for s in spins)  # drawn, one per run


def test_sweep_samples_the_plant(tmp_path):
    """--mass-sigma, --inertia-sigma, --com-shift-sigma and --wind-sigma draw around the scenario's
    [plant] values (here a heavier base and a 1 N wind) into sweep.csv; without a [plant] table the
    options say what to add; a relative deviation that draws a non-positive factor is refused."""
    import csv

    import numpy as np

    from aeromanip.experiment import shipped_scenario

    short = shipped_scenario("reach").read_text().replace("duration = 4.0", "duration = 0.5")
    sc = tmp_path / "short.toml"
    sc.write_text(short + '\n[plant]\nmass_scale = { base = 1.2 }\n[plant.wind]\nforce = [1.0, 0.0, 0.0]\n')
    out = tmp_path / "sweep"
    res = CliRunner().invoke(app, ["sweep", str(sc), "--runs", "40", "--out", str(out), "--com-sigma", "0", "--rpy-sigma", "0",
                                   "--joint-sigma", "0", "--mass-sigma", "0.1", "--inertia-sigma", "0.05",
                                   "--com-shift-sigma", "0.01", "--wind-sigma", "0.5"])
    assert res.exit_code == 0, res.output
    with (out / "sweep.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "stop_check"}
    assert len(rows) == 40 and {"mass_scale_base", "inertia_scale_link1", "com_shift_base_z", "wind_x"} <= set(col)
    # means within 3 standard errors of the scenario's values, spreads near the sigmas
    for name, mean, sigma in (("mass_scale_base", 1.2, 0.12), ("mass_scale_link1", 1.0, 0.1),
                              ("inertia_scale_link2", 1.0, 0.05), ("com_shift_base_y", 0.0, 0.01),
                              ("wind_x", 1.0, 0.5), ("wind_z", 0.0, 0.5)):
        assert abs(col[name].mean() - mean) < 3 * sigma / np.sqrt(40), name
        assert 0.6 < col[name].std() / sigma < 1.4, name
    assert np.ptp(col["final_com_error_m"]) > 0  # the runs differ

    bare = tmp_path / "bare.toml"
    bare.write_text(short)
    res = CliRunner().invoke(app, ["sweep", str(bare), "--runs", "2", "--out", str(tmp_path / "o"), "--mass-sigma", "0.1"])
    assert res.exit_code == 2 and "--mass-sigma: " in res.output and "add a [plant] table" in res.output
    res = CliRunner().invoke(app, ["sweep", str(sc), "--runs", "2", "--out", str(tmp_path / "o"), "--wind-sigma", "1",
                                   "--mass-sigma", "5"])
    assert res.exit_code == 2 and "--mass-sigma: 5 draws a non-positive factor" in res.output
