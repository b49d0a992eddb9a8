"""`aeromanip reach` writes every output and prints the summary."""

import json

from typer.testing import CliRunner

from aeromanip.cli.main import app


def test_reach_command(tmp_path):
    out = tmp_path / "reach"
    res = CliRunner().invoke(app, ["reach", "--out", str(out), "--controller", "euler"])
    assert res.exit_code == 0, res.output
    for name in ("trajectory.csv", "summary.json", "history.png", "frames.png", "reach.gif"):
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
    res = CliRunner().invoke(app, ["reach", "--out", str(out), "--no-gif", "--actuators", "0.02"])
    assert res.exit_code == 0, res.output
    assert "saturated in" in res.output
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert [f"w_{i}" for i in range(1, 7)] == header[-6:]
    assert not (out / "reach.gif").exists()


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
