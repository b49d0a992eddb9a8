"""Disturbance estimation (docs/ESTIMATION.md): the Lyapunov identity with constant disturbances on
the plant, the observers' error dynamics, the nominal law unchanged, and a closed-loop demonstration.
The disturbed plant is that of tests/disturbance_ref.py: a force ``d`` on the CoM and generalized
torques ``d_tau``, both constant here.
"""

import casadi as ca
import numpy as np
import pytest

from aeromanip.control import GainError, Gains, Reference, make_controller
from aeromanip.dynamics.com import com_map, reduced_mass_matrix
from aeromanip.model import load_urdf
from aeromanip.model.state import StateLayout
from aeromanip.reference import Hold, MinSnap
from conftest import random_states
from disturbance_ref import BOTH, disturbed_rates, lyapunov_rates_with_disturbance, observer_gains, pushed_rates, stack

LAWS = [("geometric", "exp"), ("geometric", "cay"), ("geometric", "rod2"), ("euler", None)]


def _reference(n):
    com = MinSnap([0.0, 2.0, 4.0], [[0, 0, 0], [0.5, 0.2, 0.3], [1.0, 0.5, 0.3]])
    return Reference(com, MinSnap([0.0, 4.0], [[0.0], [0.5]]), MinSnap([0.0, 4.0], [np.zeros(n), np.linspace(0.5, -0.3, n)]))


def _controller(model, kind, retraction, estimate=BOTH, gains=None):
    return make_controller(model, _reference(model.n), kind, retraction or "cay", gains, estimate=estimate)


def _disturbances(model, seed):
    rng = np.random.default_rng(seed)
    return [ca.DM(v) for v in (rng.normal(size=3) * 2.0, rng.normal(size=3 + model.n) * 0.3,
                               rng.normal(size=3) * 2.0, rng.normal(size=3 + model.n) * 0.3)]


@pytest.mark.parametrize("kind,retraction", LAWS)
def test_lyapunov_rate_with_constant_disturbances(hexrotor, kind, retraction):
    """Along the true flow with constant (d, d_tau) and estimates held at (d_hat, d_tau_hat):
    dV/dt = Vdot_design + (dV/dp_dot) d_tilde/m + (dV/dxi) M^{-1} d_tau_tilde, pointwise."""
    c = _controller(hexrotor, kind, retraction)
    d, d_tau, d_hat, d_tau_hat = _disturbances(hexrotor, 5)
    rates = lyapunov_rates_with_disturbance(c, [(*s, d_hat, d_tau_hat) for s in random_states(hexrotor, 10, seed=6)], d, d_tau)
    assert len(rates) >= 8
    dV, design, corr = rates.T
    assert np.abs(corr).max() > 1e-2 * np.abs(design).max()  # the disturbance terms are not negligible here
    np.testing.assert_allclose(dV, design + corr, rtol=1e-8, atol=1e-8 * np.abs(design).max())


@pytest.mark.parametrize("kind,retraction", LAWS)
def test_exact_estimates_restore_the_design_rate(any_model, kind, retraction):
    """With d_hat = d and d_tau_hat = d_tau the disturbed plant decays at exactly Vdot_design."""
    c = _controller(any_model, kind, retraction)
    d, d_tau, _, _ = _disturbances(any_model, 7)
    rates = lyapunov_rates_with_disturbance(c, [(*s, d, d_tau) for s in random_states(any_model, 8, seed=8)], d, d_tau)
    assert len(rates) >= 6
    dV, design, corr = rates.T
    assert np.all(design < 0)
    assert np.abs(corr).max() <= 1e-12 * np.abs(design).max()
    np.testing.assert_allclose(dV, design, rtol=1e-8, atol=1e-8 * np.abs(design).max())


@pytest.mark.parametrize("estimate", [("force",), ("torque",), BOTH])
@pytest.mark.parametrize("kind", ["geometric", "euler"])
@pytest.mark.parametrize("applied", ["law", "other"])
def test_estimation_errors_decay_at_the_observer_rates(hexrotor, estimate, kind, applied):
    """d/dt (d - d_hat) = -K (d - d_hat) along the disturbed plant flow, pointwise (AD), at observer
    states away from the start; with the law's own lift and torques, or others applied (observer_rate)."""
    rng = np.random.default_rng(9)
    c = _controller(hexrotor, kind, "cay", estimate, Gains.build(hexrotor, ko=[3.0, 7.0, 11.0], ki=rng.uniform(2, 20, 5)))
    d, d_tau, _, _ = _disturbances(hexrotor, 10)
    L = StateLayout(hexrotor.n)
    t, x, u, ud = ca.SX.sym("t"), ca.SX.sym("x", L.size), ca.SX.sym("u"), ca.SX.sym("ud")
    obs = ca.SX.sym("obs", c.observer_start.numel_out())
    out = dict(zip(c.law.name_out(), c.law(t, x, u, ud, c.reference.values, obs)))
    if applied == "law":
        u_a, tau_a, obs_rate = u, out["tau"], out["obs_rate"]
    else:
        u_a, tau_a = ca.SX.sym("u_a"), ca.SX.sym("tau_a", 3 + hexrotor.n)
        obs_rate = c.observer_rate(x, u_a, tau_a, obs)
    xdot = disturbed_rates(hexrotor, x, u_a, tau_a, d, d_tau)
    est = out["estimates"]
    error_rate = -ca.jtimes(est, ca.vertcat(x, obs), ca.vertcat(xdot, obs_rate))  # d, d_tau constant
    K, dist = observer_gains(c), stack(c, d, d_tau)
    inputs = [t, x, u, ud, obs] + ([] if applied == "law" else [u_a, tau_a])
    f = ca.Function("f", inputs, [error_rate, -K * (dist - est), est])
    for s in random_states(hexrotor, 6, seed=11):
        o = np.array(c.observer_start(s[1])).ravel() + rng.normal(size=obs.numel())
        extra = [] if applied == "law" else [rng.uniform(15, 25), rng.normal(size=5)]
        got, expected, e = (np.array(v).ravel() for v in f(*s, o, *extra))
        assert np.abs(e).max() > 1.0  # the estimates are far from zero here
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


@pytest.mark.parametrize("kind,retraction", LAWS)
def test_estimates_start_at_zero_and_then_the_law_is_the_nominal_one(any_model, kind, retraction):
    """At obs = observer_start(x) the estimates vanish and every output of the estimating law equals
    the nominal law's; the nominal law has no observer states, rates or estimates."""
    nominal, estimating = _controller(any_model, kind, retraction, ()), _controller(any_model, kind, retraction)
    assert nominal.law.nnz_in(5) == nominal.law.nnz_out(9) == nominal.law.nnz_out(10) == 0
    assert estimating.law.nnz_in(5) == estimating.law.nnz_out(10) == 6 + any_model.n
    ref = nominal.reference.values
    for t, x, u, ud in random_states(any_model, 5, seed=12):
        o = estimating.observer_start(x)
        a, b = nominal.law(t, x, u, ud, ref, np.zeros(0)), estimating.law(t, x, u, ud, ref, o)
        assert np.all(np.array(b[10]) == 0)
        for i in range(9):
            np.testing.assert_allclose(np.array(b[i]), np.array(a[i]), rtol=1e-15, atol=0)


def test_observer_gains_are_validated_and_listed(hexrotor):
    g = Gains.build(hexrotor, ko=5.0, ki=[1, 2, 3, 4, 5])
    assert g.as_dict()["ko"] == [5.0] * 3 and g.as_dict()["ki"] == [1, 2, 3, 4, 5]
    assert Gains.build(hexrotor).as_dict()["ki"] == [10.0] * 5
    with pytest.raises(GainError, match=r"controller.gains.ko: every entry must be positive"):
        Gains.build(hexrotor, ko=-1.0)
    with pytest.raises(GainError, match=r"controller.gains.ki: expected a number or a list of 5"):
        Gains.build(hexrotor, ki=[1.0, 2.0])
    with pytest.raises(GainError, match=r"controller.gains.ki must be finite, got \[nan\]"):
        Gains.build(hexrotor, ki=float("nan"))
    with pytest.raises(ValueError, match=r"controller.estimate: unknown estimate 'wind'"):
        make_controller(hexrotor, _reference(2), estimate=("force", "wind"))


def _heavier_base(tmp_path):
    """The hexrotor preset with a 10 % heavier base (mass and inertia), as a separate plant model."""
    from importlib.resources import files

    text = (files("aeromanip.model") / "data" / "hexrotor_arm.urdf").read_text()
    old = '<mass value="1.5"/>\n      <inertia ixx="0.0347" ixy="0" ixz="0" iyy="0.0459" iyz="0" izz="0.0760"/>'
    assert old in text
    path = tmp_path / "heavier.urdf"
    new = '<mass value="1.65"/>\n      <inertia ixx="0.03817" ixy="0" ixz="0" iyy="0.05049" iyz="0" izz="0.0836"/>'
    path.write_text(text.replace(old, new))
    return load_urdf(path)


def _fly(controller, plant, wind, duration, dt):
    """Classical RK4 on (x, u, u_dot, obs) with the law at every stage, from rest on the reference;
    the plant is its own model under a constant world force ``wind`` (N) at the base origin.
    Returns the law's outputs and the plant state at the end."""
    law, n = controller.law, controller.model.n
    nx = StateLayout(n).size
    tt, z = ca.SX.sym("t"), ca.SX.sym("z", nx + 2 + law.nnz_in(5))
    x, u, ud, obs = z[:nx], z[nx], z[nx + 1], z[nx + 2 :]
    out = dict(zip(law.name_out(), law(tt, x, u, ud, controller.reference.values, obs)))
    xdot = pushed_rates(plant, x, u, out["tau"], ca.DM(wind), ca.DM.zeros(3 + n))
    f = ca.Function("f", [tt, z], [ca.vertcat(xdot, ud, out["uddot"], out["obs_rate"])])
    T, Z = ca.MX.sym("t"), ca.MX.sym("z", z.numel())
    k1 = f(T, Z)
    k2 = f(T + dt / 2, Z + dt / 2 * k1)
    k3 = f(T + dt / 2, Z + dt / 2 * k2)
    k4 = f(T + dt, Z + dt * k3)
    step = ca.Function("step", [Z, T], [Z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    steps = int(round(duration / dt))
    model, r0 = controller.model, controller.reference.joints.points[0]
    p0 = controller.reference.com.points[0] - np.array(model.f_com(r0)).ravel()
    x0 = StateLayout(n).join(p0, np.eye(3), r0, np.zeros(model.nv))
    z0 = np.r_[x0, model.total_mass * model.gravity, 0.0, np.array(controller.observer_start(x0)).ravel()]
    zT = np.array(step.mapaccum(steps)(z0, np.arange(steps) * dt))[:, -1]
    final = law(duration, zT[:nx], zT[nx], zT[nx + 1], controller.reference.values, zT[nx + 2 :])
    return {k: np.array(v).ravel() for k, v in zip(law.name_out(), final)}, zT[:nx]


@pytest.mark.parametrize("kind", ["geometric", "euler"])
def test_estimation_removes_the_errors_of_wind_and_a_heavier_base(hexrotor, tmp_path, kind):
    """Plant: base 10 % heavier than the model, 1 N constant wind along world x on the base. The
    nominal law is left with large CoM and joint errors; the force observer removes the CoM error,
    the torque observer the joint error (the CoM change of coordinates splits both disturbances
    into a CoM force and generalized torques), both together remove both."""
    plant = _heavier_base(tmp_path)
    com = MinSnap([0.0, 2.0], [[0, 0, 0], [0.5, 0.2, 0.3]])
    ref = Reference(com, Hold([0.0]), MinSnap([0.0, 2.0], [[0.0, 0.0], [0.5, -0.3]]))
    wind, extra_weight = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, -0.15 * hexrotor.gravity])
    for estimate in ((), ("force",), ("torque",), BOTH):
        out, x = _fly(make_controller(hexrotor, ref, kind, "cay", estimate=estimate), plant, wind, 5.0, 0.002)
        com_error = np.linalg.norm(out["com"] - out["com_ref"])
        joint_error = np.abs(x[12:14] - out["joints_ref"]).max()
        assert (com_error < 1e-4) == ("force" in estimate) and (com_error > 0.05) == ("force" not in estimate)
        assert (joint_error < 1e-5) == ("torque" in estimate) and (joint_error > 0.05) == ("torque" not in estimate)
    # at rest, the wind and the extra weight (both at the base origin) are a CoM force and the
    # generalized torques -S^T R^T (force), as the estimates say
    _, R, r, _ = StateLayout(hexrotor.n).split(x)
    force = wind + extra_weight
    np.testing.assert_allclose(out["estimates"][:3], force, atol=1e-4)
    np.testing.assert_allclose(out["estimates"][3:], -np.array(com_map(hexrotor)(r)).T @ R.T @ force, atol=1e-4)


def test_the_torque_observers_momentum_and_rates_are_the_dense_forms(every_model):
    """The observer's M(r) xi and its model rate (32), by the Newton-Euler passes, equal the dense
    reduced mass matrix and momentum_rates at random states, lifts and torques."""
    from aeromanip.control.observer import momentum_observer
    from aeromanip.dynamics.com import momentum_rates

    model, n = every_model, every_model.n
    R, r, xi, pdot = ca.SX.sym("R", 3, 3), ca.SX.sym("r", n), ca.SX.sym("xi", 3 + n), ca.SX.sym("pdot", 3)
    u, tau = ca.SX.sym("u"), ca.SX.sym("tau", 3 + n)
    obs = momentum_observer(model, Gains.build(model), ("torque",), R, r, xi, pdot)
    f = ca.Function("f", [r, xi, u, tau], [obs.start, obs.model_rate(u, tau)])
    rng = np.random.default_rng(11)
    for _ in range(3):
        rv, xv, uv, tv = rng.uniform(-1, 1, n), rng.uniform(-1, 1, 3 + n), rng.uniform(5, 20), rng.uniform(-1, 1, 3 + n)
        h, rate = (np.array(o).ravel() for o in f(rv, xv, uv, tv))
        h_ref = np.array(reduced_mass_matrix(model)(rv) @ xv).ravel()
        rate_ref = np.array(momentum_rates(model)(rv, xv, uv, tv)).ravel()
        np.testing.assert_allclose(h, h_ref, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(h_ref).max()))
        np.testing.assert_allclose(rate, rate_ref, rtol=1e-10, atol=1e-10 * max(1.0, np.abs(rate_ref).max()))
