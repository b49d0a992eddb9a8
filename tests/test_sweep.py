"""Sweeps: every run equals the single simulation from the same offsets; stops are reported per run."""

from dataclasses import replace

import numpy as np
import pytest

from aeromanip.experiment import ControllerSpec, Waypoints, build, load_scenario, shipped_scenario, simulate
from aeromanip.sweep import sweep


def test_sweep_runs_match_single_simulations():
    sc = replace(load_scenario(shipped_scenario("reach")), duration=1.5)
    rng = np.random.default_rng(0)
    dc = rng.normal(scale=0.05, size=(5, 3))
    drpy = rng.normal(scale=0.1, size=(5, 3))
    seen = []
    res = sweep(sc, com_offsets=dc, rpy_offsets=drpy, chunk=2, progress=lambda *a: seen.append(a))  # several chunks
    assert not res.stopped.any() and seen == [(2, 5), (4, 5), (5, 5)]
    for k in (0, 3):
        # joint offsets: the scenario's own, as in the sweep
        single = simulate(replace(sc, initial=replace(sc.initial, com_offset=dc[k], rpy_offset=drpy[k]))).summary
        assert res.final_com_error_m[k] == pytest.approx(single["final_com_error_m"], rel=1e-9, abs=1e-15)
        assert res.max_com_error_m[k] == pytest.approx(single["max_com_error_m"], rel=1e-9)
        assert res.final_tip_error_m[k] == pytest.approx(single["final_tip_error_m"], rel=1e-9, abs=1e-15)


def test_sweep_reports_which_runs_stopped(tmp_path):
    sc = load_scenario(shipped_scenario("reach"))
    sc = replace(sc, controller=ControllerSpec(kind="euler"), duration=0.5)
    # a pitch offset past the Euler singularity margin stops that run at once
    res = sweep(sc, com_offsets=np.zeros((2, 3)), rpy_offsets=[[0.0, 0.0, 0.0], [0.0, 1.56, 0.0]])
    assert list(res.stopped) == [False, True]
    assert res.stop_check[1] == "beta" and res.stop_time_s[1] == 0.0
    res.to_csv(tmp_path / "sweep.csv")
    lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert lines[0].startswith("com_offset_x,") and lines[0].endswith(",stop_time_s,stop_check") and len(lines) == 3


def test_sweep_over_tip_targets():
    sc = load_scenario(shipped_scenario("reach"))
    ref = build(sc).reference
    targets = [[2.49, 0.0, 0.35], [2.3, 0.3, 0.2], [2.8, 0.0, 0.35]]  # the last is out of reach
    values = np.array([ref.values_with(tip=[ref.tip.points[0], tgt]) for tgt in targets])
    res = sweep(sc, reference_values=values)
    assert list(res.stopped) == [False, False, True]
    assert res.stop_check[2] == "reach"
    assert res.final_tip_error_m[1] < 1e-3
    tip = Waypoints(sc.reference.tip.times, [sc.reference.tip.points[0], targets[1]])
    single = simulate(replace(sc, reference=replace(sc.reference, tip=tip))).summary
    assert res.final_tip_error_m[1] == pytest.approx(single["final_tip_error_m"], rel=1e-9, abs=1e-15)
