"""Region-of-attraction study: Haar-uniform draws by angle bin, one sweep per law from the same
draws, outcomes as defined, the CSV, the figure and the command."""

import csv
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from aeromanip.cli.main import app
from aeromanip.dynamics.euler import rot_xyz
from aeromanip.experiment import build, load_scenario
from aeromanip.lie.so3 import exp as so3_exp
from aeromanip.study import LAWS, StudyError, attitude_samples, outcome, study_roa
from aeromanip.sweep import sweep

ROA = Path(__file__).parents[1] / "examples" / "roa.toml"


def test_samples_are_uniform_over_so3_and_stratified():
    s = attitude_samples(90_000, bins=1, seed=1)
    # Haar measure: angle density (1 - cos)/pi, mean pi/2 + 2/pi; axes uniform on the sphere
    assert s.angle.mean() == pytest.approx(math.pi / 2 + 2 / math.pi, abs=3e-3)
    assert np.abs(s.axis.mean(axis=0)).max() < 1e-2 and np.allclose(np.linalg.norm(s.axis, axis=1), 1)
    s = attitude_samples(40, bins=6, omega_max=2.0, seed=0)
    counts = np.histogram(s.angle, bins=s.edges)[0]
    assert list(counts) == [7, 7, 7, 7, 6, 6]
    assert np.linalg.norm(s.omega, axis=1).max() <= 2.0
    for k in (0, 39):  # the XYZ angles handed to the sweep are the drawn rotation
        R = np.array(so3_exp(s.angle[k] * s.axis[k]))
        np.testing.assert_allclose(np.array(rot_xyz(s.rpy[k])), R, atol=1e-12)


def test_angular_velocity_offsets_start_the_com_at_rest():
    sc = replace(load_scenario(ROA), duration=0.1)
    omega = np.array([0.5, -1.0, 2.0])
    res = sweep(sc, omega_offsets=[omega])
    exp = build(sc)
    x0, n = exp.initial_state(), exp.model.n
    c = exp.model.com(x0[12 : 12 + n])  # CoM in the base frame; its velocity there is v0 + omega x c
    x0[12 + n : 15 + n], x0[15 + n : 18 + n] = omega, -np.cross(omega, c)
    single = exp.loop.run(x0, sc.duration).data
    assert [single[f"omega_{a}"][0] for a in "xyz"] == list(omega)
    final = np.sqrt(sum((single[f"com_{a}"][-1] - single[f"com_ref_{a}"][-1]) ** 2 for a in "xyz"))
    assert res.final_com_error_m[0] == final  # the sweep started from this state


def test_a_small_study(tmp_path):
    sc = replace(load_scenario(ROA), duration=1.0)
    study = study_roa(sc, runs_per_law=8, out=tmp_path, bins=4, omega_max=0.5, seed=3)
    assert study.labels == ["euler", "geometric (exp)", "geometric (cay)", "geometric (rod2)"]
    assert [len(r.stop_check) for r in study.results] == [8] * 4
    for r in study.results:  # one set of draws for every law
        np.testing.assert_array_equal(r.rpy_offsets, study.samples.rpy)
        np.testing.assert_array_equal(r.omega_offsets, study.samples.omega)
        settled = r.settled
        assert np.all(r.final_attitude_error_rad[settled] < 0.01) and np.all(r.final_com_error_m[settled] < 0.01)
        assert np.all(r.settle_time_s[settled] <= sc.duration) and not np.any(settled & r.stopped)
    rows = list(csv.DictReader((tmp_path / "roa.csv").open()))
    assert len(rows) == 32 and {r["law"] for r in rows} == {"euler", "geometric"}
    assert [r["retraction"] for r in rows[::8]] == ["", "exp", "cay", "rod2"]
    assert [r["outcome"] for r in rows[8:16]] == outcome(study.results[1])
    assert float(rows[0]["angle_deg"]) == pytest.approx(math.degrees(study.samples.angle[0]), rel=1e-15)
    assert all(float(r["peak_torque_nm"]) > 0 for r in rows)
    assert (tmp_path / "roa.png").stat().st_size > 10_000
    table = study.table()
    assert table.splitlines()[0] == "| initial angle | euler | geometric (exp) | geometric (cay) | geometric (rod2) |"
    assert "| 0–45° |" in table and "| all: converged |" in table


def test_study_arguments_are_named():
    sc = load_scenario(ROA)
    for kwargs, message in [({"runs_per_law": 0}, "runs_per_law: expected a whole number >= 1"),
                            ({"bins": 2.5}, "bins: expected a whole number"),
                            ({"omega_max": -1.0}, "omega_max: expected a finite number >= 0"),
                            ({"laws": [("euler", "cay")]}, "laws: expected")]:
        with pytest.raises(StudyError, match=f"^{message}"):
            study_roa(sc, **kwargs)
    assert ("geometric", "cay") in LAWS


def test_study_command(tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(ROA.read_text().replace("duration = 4.0", "duration = 1.0"))
    out = tmp_path / "roa"
    res = CliRunner().invoke(app, ["study", "roa", str(scenario), "--runs", "4", "--bins", "2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "| 0–90° |" in res.output and "wrote" in res.output
    assert len((out / "roa.csv").read_text().splitlines()) == 17 and (out / "roa.png").exists()
