"""The record's channels carry their kind, and the run metrics have one definition: the same
functions give the sweeps' outcomes (CasADi, folded in the compiled loop) and the Result's summary
(numpy), equal on both paths."""

import dataclasses

import casadi as ca
import numpy as np
import pytest

import aeromanip
from aeromanip.experiment import InitialSpec, build, shipped_scenario
from aeromanip.model.names import joint_suffixes
from aeromanip.sim import channels as ch
from aeromanip.sim.result import Result

METRICS = (ch.com_error, ch.tip_error, ch.attitude_error, ch.base_torque, ch.tilt)


@pytest.fixture(scope="module")
def reach():
    """The shipped reach scenario (a tip reference), 0.3 s from an offset: (experiment, trajectory)."""
    exp = build(dataclasses.replace(aeromanip.load_scenario(shipped_scenario("reach")), duration=0.3))
    start = InitialSpec(com_offset=(0.05, -0.03, 0.02), rpy_offset=(0.1, -0.05, 0.2))
    return exp, exp.loop.run(exp.initial_state(start), 0.3)


def test_metrics_are_equal_evaluated_symbolically_and_numerically(reach):
    exp, traj = reach
    channels = exp.loop.channels
    rec = ca.SX.sym("rec", len(channels))
    sym = ch.Samples(channels, ca.vertsplit(rec))
    outs = [m(sym, ch.SYMBOLIC) for m in METRICS] + [ch.SYMBOLIC.peak(ch.joint_errors(sym, ch.SYMBOLIC))]
    rows = np.stack([traj.data[c.name] for c in channels])
    got = [np.array(g).ravel() for g in ca.Function("metrics", [rec], outs).map(rows.shape[1])(rows)]
    num = ch.Samples(channels, list(rows))
    want = [m(num, ch.NUMERIC) for m in METRICS] + [ch.NUMERIC.peak(ch.joint_errors(num, ch.NUMERIC))]
    assert all(w is not None and np.ptp(w) > 0 for w in want)  # every metric is there and varies
    for name, g, w in zip([m.__name__ for m in METRICS] + ["joint_error"], got, want):
        np.testing.assert_allclose(g, w, rtol=1e-14, atol=1e-16, err_msg=name)


def test_the_sweeps_outcomes_are_the_summarys_numbers(reach):
    exp, traj = reach
    loop = exp.loop
    X0 = loop.loop_state(exp.initial_state(InitialSpec(com_offset=(0.05, -0.03, 0.02), rpy_offset=(0.1, -0.05, 0.2))))
    out = loop.run_outcomes(X0[None], 0.3, (0.01, 0.01))
    summary = Result.from_trajectory(traj, exp.model.joints, 0.0).summary
    s = ch.Samples(traj.channels, [traj.data[c.name] for c in traj.channels])
    for key in ("max_com_error_m", "final_com_error_m", "final_joint_error_rad", "final_tip_error_m"):
        np.testing.assert_allclose(out[key][0], summary[key], rtol=1e-12, err_msg=key)
    np.testing.assert_allclose(out["peak_torque_nm"][0], ch.base_torque(s, ch.NUMERIC).max(), rtol=1e-12)
    np.testing.assert_allclose(out["final_attitude_error_rad"][0], ch.attitude_error(s, ch.NUMERIC)[-1], rtol=1e-12)


def test_every_channel_has_a_kind_and_the_kinds_find_the_columns(reach):
    exp, traj = reach
    channels = exp.loop.channels
    assert all(c.kind in ch.KINDS for c in channels)
    assert len({(c.kind, c.key) for c in channels}) == len(channels)
    joints = [c.key for c in channels if c.kind == "r"]
    assert joints == exp.model.joint_names
    assert [c.name for c in channels if c.kind == "margin"] == [f"margin_{c.name}" for c in exp.controller.checks]


def test_joint_names_clash_only_where_they_would_collide():
    assert joint_suffixes(["shoulder", "elbow"]) == {"shoulder": "_shoulder", "elbow": "_elbow"}
    assert joint_suffixes(["x", "ref_e", "r_ref_a"]) == {"x": "[x]", "ref_e": "_ref_e", "r_ref_a": "_r_ref_a"}
    assert joint_suffixes(["e", "ref_e", "dot_a", "a"]) == {"e": "[e]", "ref_e": "[ref_e]", "dot_a": "_dot_a", "a": "_a"}


def test_a_column_two_channels_would_write_is_refused_by_name():
    with pytest.raises(aeromanip.errors.ArgumentError, match=r"record column 'tau\[x\]' would hold both joint_tau 'x' and"):
        ch.check_unique([ch.Channel("tau[x]", "N m", "joint_tau", "x"), ch.Channel("tau[x]", "N m", "joint_tau", "ref[x]")])
