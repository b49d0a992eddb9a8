"""Runs in SIMD lanes: the generated lanes kernel gives the scalar compiled loop's outcomes bit for
bit (per-run and shared references, stops, sensor noise, a sampled plant, partial lane groups);
steps without a lane form keep the scalar loop."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from aeromanip import compiled, simd
from aeromanip.experiment import ControllerSpec, PlantSpec, SensorSpec, WindSpec, build, load_scenario, shipped_scenario
from aeromanip.sweep import sweep

WIDEST = simd._cpu_lanes()
needs_lanes = pytest.mark.skipif(WIDEST == 0, reason="no AVX2 or AVX-512 unit, or no compiler targeting it")
FIELDS = ("final_com_error_m", "max_com_error_m", "final_joint_error_rad", "final_tip_error_m", "final_attitude_error_rad",
          "peak_torque_nm", "settle_time_s", "stop_time_s")


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


@pytest.fixture
def compiling(cache, monkeypatch):
    monkeypatch.setenv(compiled.CACHE_ENV, str(cache))
    monkeypatch.setenv(compiled.COMPILE_ENV, "1")
    return cache


def _case(name):
    """(scenario, sweep keyword arguments) of a case: 5 runs, so the last lane group is partial."""
    sc = load_scenario(shipped_scenario("reach"))
    rng = np.random.default_rng(1)
    kw = {"com_offsets": 0.03 * rng.standard_normal((5, 3)), "rpy_offsets": 0.1 * rng.standard_normal((5, 3))}
    if name == "tip targets":  # a reference per run, the third out of reach (a check stops it)
        ref = build(sc).reference
        targets = ([2.49, 0.0, 0.35], [2.3, 0.3, 0.2], [2.8, 0.0, 0.35], [2.49, 0.0, 0.35], [2.4, -0.2, 0.3])
        kw["reference_values"] = np.array([ref.values_with(tip=[ref.tip.points[0], t]) for t in targets])
        return replace(sc, duration=2.6), kw
    if name == "euler stops":  # shared references, one run stopped at once by the Euler law's singularity margin
        kw["com_offsets"][1], kw["rpy_offsets"][1] = 0.0, [0.0, 1.56, 0.0]
        return replace(sc, controller=ControllerSpec(kind="euler"), duration=0.6), kw
    # sensor noise (a per-step input shared by the runs) and a sampled plant (parameters in the state)
    sc = replace(sc, duration=0.6, plant=PlantSpec(wind=WindSpec(force=(0.5, 0.0, 0.0))),
                 sensors=SensorSpec(position=1e-3, angular_rate=0.01, seed=4))
    return sc, kw | {"plant": {"mass_scale": [1.0, 1.1, 0.9, 1.05, 0.95]}}


def _outcomes(sc, kw, lanes, monkeypatch):
    """The sweep's result with ``lanes`` (0: the scalar loop) and the lane counts of the kernel calls it made."""
    monkeypatch.setenv(simd.SIMD_ENV, str(lanes))
    calls, call = [], simd.LaneKernel.__call__
    monkeypatch.setattr(simd.LaneKernel, "__call__", lambda self, *a, **k: (calls.append(self.lanes), call(self, *a, **k))[1])
    with np.errstate(over="ignore", invalid="ignore"):
        return sweep(sc, chunk=5, **kw), set(calls)


@needs_lanes
@pytest.mark.parametrize("case,lanes", [("tip targets", WIDEST), ("tip targets", 4), ("tip targets", 1),
                                        ("euler stops", WIDEST), ("noise and plant", WIDEST)])
def test_runs_in_lanes_equal_the_scalar_loop_bit_for_bit(case, lanes, compiling, monkeypatch):
    sc, kw = _case(case)
    scalar, none = _outcomes(sc, kw, 0, monkeypatch)
    lane, used = _outcomes(sc, kw, lanes, monkeypatch)
    assert none == set() and used == {lanes}
    for k in FIELDS:
        np.testing.assert_array_equal(getattr(lane, k), getattr(scalar, k), err_msg=k)
    assert lane.stop_check == scalar.stop_check
    if case != "noise and plant":
        assert any(scalar.stop_check)


@needs_lanes
def test_a_step_without_a_lane_form_keeps_the_scalar_loop(compiling, monkeypatch):
    """With records decimated, a record's other steps are a mapaccum (no SX function): the
    generator declines and the sweep runs the scalar loop."""
    sc, kw = _case("euler stops")
    sc = replace(sc, record_dt=0.01)
    monkeypatch.setenv(simd.SIMD_ENV, str(WIDEST))
    loop = build(sc).loop
    assert loop._lanes() is None
    step = loop._outcome_step()
    with pytest.raises(simd.Unsupported, match="is a MXFunction, not an SX function"):
        simd.kernel_source(step, WIDEST, [step.nnz_in(i) for i in range(2, step.n_in())])
    res, used = _outcomes(sc, kw, WIDEST, monkeypatch)
    assert used == set() and list(res.stopped) == [False, True, False, False, False]


def test_the_generator_names_what_it_cannot_translate():
    x = ca.SX.sym("x", 2)
    step = ca.Function("odd_step", [x, ca.SX.sym("t")], [ca.vertcat(ca.erfinv(x[0]), x[1])])
    with pytest.raises(simd.Unsupported, match="odd_step: instruction 1 is CasADi operation"):
        simd.kernel_source(step, 4, [])
    with pytest.raises(simd.Unsupported, match=r"expected \(X, t, per-step inputs \[3\]\)"):
        simd.kernel_source(step, 4, [3])


def test_each_operation_in_lanes_is_the_scalar_one(compiling):
    """Every operation the generator translates, on lanes holding ordinary values, signed zeros,
    infinities and NaN: the same bits as CasADi's compiled C, lane by lane (one lane group of
    8, 4 and 1 lanes)."""
    X = ca.SX.sym("X", 2)
    a, b = X[0], X[1]
    exprs = [a + b, a - b, a * b, a / b, a < b, a <= b, a == b, a != b, ca.logic_and(a, b), ca.logic_or(a, b),
             ca.if_else(a, b, 3.0), ca.fmin(a, b), ca.fmax(a, b), ca.atan2(a, b), a ** b, a ** 3, ca.fmod(a, b),
             ca.copysign(a, b), ca.hypot(a, b), -a, a * a, 2 * a, 1 / a, ca.logic_not(a), ca.sqrt(a), ca.fabs(a),
             ca.sign(a), ca.exp(a), ca.log(a), ca.sin(a), ca.cos(a), ca.tan(a), ca.asin(a), ca.acos(a), ca.atan(a),
             ca.floor(a), ca.ceil(a), ca.erf(a), ca.sinh(a), ca.cosh(a), ca.tanh(a), ca.asinh(a), ca.acosh(a),
             ca.atanh(a), ca.log1p(a), ca.expm1(a), ca.inf * a, np.nan + a]
    f = ca.Function("ops", [X], [ca.vertcat(*exprs)])
    ops = {f.instruction_id(k) for k in range(f.n_instructions())} - {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST}
    assert ops == (set(simd._BINARY) | set(simd._UNARY)) - {ca.OP_ASSIGN, ca.OP_CONSTPOW}  # all but two CasADi folds
    # the state (lanes, 2 values each) -> the state after one step: the outputs repacked as states
    values = [0.3, -0.7, 0.0, -0.0, 1.0, 2.5, np.inf, -np.inf, np.nan, 1e-300, -3.0, 0.5]
    pairs = np.array([(x, y) for x in values for y in values])
    expected = np.array(compiled.compile_function(f)(pairs.T)).T
    n = len(exprs)
    Z = ca.SX.sym("Z", n)
    step = ca.Function("ops_step", [Z, ca.SX.sym("t")], [ca.substitute(ca.vertcat(*exprs), X, Z[:2])])
    for lanes in (8, 4, 1):
        if lanes > 1 and lanes > WIDEST:
            continue
        kernel = simd.LaneKernel.of(step, [], lanes)
        state = np.zeros((len(pairs), n))
        state[:, :2] = pairs
        kernel(state, np.zeros(1), [], [], threads=1)
        np.testing.assert_array_equal(state.view(np.int64), expected.view(np.int64), err_msg=f"{lanes} lanes")
