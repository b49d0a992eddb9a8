"""Sweeps: every run equals the single simulation from the same offsets; stops are reported per run."""

import numpy as np
import pytest

from aeromanip.scenario import load_scenario, shipped_scenario, simulate
from aeromanip.sweep import sweep


def test_sweep_runs_match_single_simulations():
    sc = load_scenario(shipped_scenario("reach"))
    sc.duration = 1.5
    rng = np.random.default_rng(0)
    dc = rng.normal(scale=0.05, size=(5, 3))
    drpy = rng.normal(scale=0.1, size=(5, 3))
    res = sweep(sc, com_offsets=dc, rpy_offsets=drpy, chunk=2)  # several chunks
    assert not res.stopped.any()
    for k in (0, 3):
        sc.com_offset, sc.rpy_offset, sc.joint_offset = dc[k], drpy[k], np.zeros(2)
        single = simulate(sc).summary
        assert res.final_com_error_m[k] == pytest.approx(single["final_com_error_m"], rel=1e-9, abs=1e-15)
        assert res.max_com_error_m[k] == pytest.approx(single["max_com_error_m"], rel=1e-9)
        assert res.final_tip_error_m[k] == pytest.approx(single["final_tip_error_m"], rel=1e-9, abs=1e-15)


def test_sweep_reports_which_runs_stopped(tmp_path):
    sc = load_scenario(shipped_scenario("reach"))
    sc.kind, sc.retraction, sc.duration = "euler", None, 0.5
    # a pitch offset past the Euler singularity margin stops that run at once
    res = sweep(sc, rpy_offsets=[[0.0, 0.0, 0.0], [0.0, 1.56, 0.0]])
    assert list(res.stopped) == [False, True]
    assert res.stop_check[1] == "beta" and res.stop_time_s[1] == 0.0
    res.to_csv(tmp_path / "sweep.csv")
    lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert lines[0].startswith("com_offset_x,") and lines[0].endswith(",stop_time_s,stop_check") and len(lines) == 3
