"""The held control period, one definition for the compiled loop and FlightController: the
dynamic extension's closed form is what RK4 gives for a held u_ddot (the integration the compiled
loop used before, to round-off), the observers take Controller.observer_step with the lift and
torques the plant gets, and the rotors' allocation (or the lagging motors) gives the wrench."""

import dataclasses
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import aeromanip
from aeromanip.control.hold import held_period

TRACK = Path(__file__).parents[2] / "examples" / "track.toml"


@pytest.fixture(scope="module")
def experiment():
    return aeromanip.build(dataclasses.replace(aeromanip.load_scenario(TRACK), duration=0.1))


def symbols(c):
    """Symbols of the plant state, u, u_dot, the observer states and the law's outputs by name."""
    x, u, udot, obs = (ca.SX.sym(k, c.inputs.size_of(k)) for k in ("x", "u", "udot", "obs"))
    return x, u, udot, obs, {k: ca.SX.sym(k, c.outputs.size_of(k)) for k in c.outputs.names}


def rk4(y, a, h):
    """One RK4 step of (u, u_dot)' = (u_dot, a), a held."""
    f = lambda yy: np.array([yy[1], a])  # noqa: E731
    k1 = f(y)
    k2 = f(y + h / 2 * k1)
    k3 = f(y + h / 2 * k2)
    k4 = f(y + h * k3)
    return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


@pytest.mark.parametrize("substeps", [1, 2, 10])
def test_the_extension_is_rk4s_for_a_held_uddot(experiment, substeps):
    x, u, udot, obs, law = symbols(experiment.controller)
    period = 0.004
    held = held_period(experiment.controller, x, u, udot, obs, law, period)
    closed = ca.Function("closed", [u, udot, law["uddot"]], [held.extension])
    rng = np.random.default_rng(substeps)
    for _ in range(20):
        y0, a = np.array([rng.uniform(5, 50), rng.normal(scale=20)]), rng.normal(scale=500)
        y = y0
        for _ in range(substeps):
            y = rk4(y, a, period / substeps)
        np.testing.assert_allclose(np.array(closed(*y0, a)).ravel(), y, rtol=1e-14, atol=1e-12)


def evaluated(fn_in, exprs, rng):
    """``exprs`` at random values of the symbols ``fn_in``."""
    f = ca.Function("f", fn_in, exprs)
    return [np.array(v) for v in f(*[rng.normal(size=s.numel()) for s in fn_in])]


def test_the_observers_step_with_what_the_plant_gets(experiment):
    exp = aeromanip.build(dataclasses.replace(experiment.scenario,
                                              controller=dataclasses.replace(experiment.scenario.controller, estimate=("force", "torque"))))
    c = exp.controller
    x, u, udot, obs, law = symbols(c)
    held = held_period(c, x, u, udot, obs, law, 0.002)
    want = c.observer_step(x, u, law["tau"][:3], law["tau"][3:], law["losses"], obs, 0.002)
    assert held.wrench is None and obs.numel() == 6 + c.model.n
    got, expected = evaluated([x, u, udot, obs, *law.values()], [held.obs, want], np.random.default_rng(0))
    np.testing.assert_array_equal(got, expected)


def test_rotors_allocate_once_and_lagging_motors_give_the_wrench(experiment):
    c, layout = experiment.controller, experiment.model.rotors
    x, u, udot, obs, law = symbols(c)
    motors = ca.SX.sym("v", len(layout.rotors))
    held = held_period(c, x, u, udot, obs, law, 0.002, layout)
    lagged = held_period(c, x, u, udot, obs, law, 0.002, layout, motors)
    v_cmd, _, wrench, stage = layout.f_allocate(u, law["tau"][:3])
    pairs = ((held.commanded, v_cmd), (held.wrench, wrench), (held.rotors, v_cmd), (held.saturated, stage > 1),
             (lagged.commanded, v_cmd), (lagged.rotors, motors), (lagged.wrench, layout.f_wrench(motors)))
    f_in = [u, law["tau"], motors]
    tau = np.r_[0.1, -0.2, 0.05, np.zeros(c.model.n)]
    f = ca.Function("f", f_in, [e for p in pairs for e in p])
    values = [np.array(v) for v in f(c.model.total_mass * 9.81, tau, np.full(motors.numel(), 400.0))]
    for k in range(0, len(values), 2):
        np.testing.assert_array_equal(values[k], values[k + 1])
