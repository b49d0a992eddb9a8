"""`aeromanip codegen`: the standalone C controller compiles and agrees with the Python evaluation."""

import subprocess

import numpy as np
import pytest
from typer.testing import CliRunner

from aeromanip.cli.main import app
from aeromanip.compiled import c_compiler
from aeromanip.experiment import build, load_scenario, shipped_scenario


@pytest.mark.parametrize("kind", ["geometric", "euler"])
def test_generated_controller_matches_python(tmp_path, kind):
    cc = c_compiler()
    assert cc is not None, "the test machine has a C compiler"
    src = shipped_scenario("reach").read_text()
    if kind == "euler":
        src = src.replace('kind = "geometric"\nretraction = "cay"', 'kind = "euler"')
    path = tmp_path / "s.toml"
    path.write_text(src)
    out = tmp_path / "gen"
    res = CliRunner().invoke(app, ["codegen", str(path), "--out", str(out)])
    assert res.exit_code == 0, res.output
    exe = tmp_path / "example"
    subprocess.run([*cc, str(out / "example.c"), str(out / "aeromanip_controller.c"), "-lm", "-o", str(exe)], check=True)
    printed = np.array([float(v) for v in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()])

    sc = load_scenario(path)
    exp = build(sc)
    c, m = exp.controller, exp.model
    x0 = exp.initial_state(sc.initial)
    expected = np.concatenate([np.atleast_1d(np.array(v).ravel())
                               for v in c.law(0.0, x0, m.total_mass * m.gravity, 0.0, exp.reference.values, c.observer_start(x0))])
    assert printed.shape == expected.shape
    np.testing.assert_allclose(printed, expected, rtol=1e-13, atol=1e-12)
    assert "arg[1] x" in (out / "README.txt").read_text()
