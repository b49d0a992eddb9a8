"""The command line runs the main job and reports bad options."""

from typer.testing import CliRunner

from aeromanip.cli.main import app

runner = CliRunner()


def test_hover_prints_a_result():
    res = runner.invoke(app, ["hover", "--duration", "0.2"])
    assert res.exit_code == 0, res.output
    assert "hover for 0.200 s at u = 18.6390 N" in res.output  # 1.9 kg * 9.81 m/s^2
    assert "final base position [0. 0. 0.] m" in res.output


def test_bad_option_exits_nonzero():
    res = runner.invoke(app, ["hover", "--dt", "-1"])
    assert res.exit_code != 0
    assert "dt must be positive" in res.output
