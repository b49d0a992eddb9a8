"""Helpers for closed-loop tests: scenarios written to a temporary folder, Lyapunov checks."""

import numpy as np
import pytest

from aeromanip.experiment import load_scenario, simulate

EXAMPLE = """
duration = {duration}
dt = 0.001
[model]
{model}
[controller]
kind = "{kind}"
{retraction}
[reference]
com_times = [0.0, 2.0, 4.0]
com_points = [[0,0,0], [0.5,0.2,0.3], [1.0,0.5,0.3]]
yaw_times = [0.0, 4.0]
yaw_values = [0.0, 0.5]
joint_times = [0.0, 4.0]
joint_values = [{joints0}, {joints1}]
[initial]
com_offset = [0.2, -0.1, 0.1]
rpy_offset = [0.2, 0.1, 0.0]
joint_offset = {joint_offset}
"""


@pytest.fixture
def write_scenario(tmp_path):
    counter = iter(range(1000))

    def write(text: str):
        path = tmp_path / f"scenario{next(counter)}.toml"
        path.write_text(text)
        return path

    return write


def example_text(kind="geometric", retraction="cay", model='preset = "hexrotor-arm"', n=2, duration=4.0):
    j0 = [0.0] * n
    j1 = [0.5, -0.3, 0.4, -0.2][:n]
    off = [0.1, -0.1, 0.05, -0.05][:n]
    return EXAMPLE.format(
        duration=duration,
        model=model,
        kind=kind,
        retraction=f'retraction = "{retraction}"' if kind == "geometric" else "",
        joints0=j0,
        joints1=j1,
        joint_offset=off,
    )


def lyapunov_rate_error(result):
    """Pointwise |dV/dt (central differences) - Vdot_design| relative to |Vdot_design|, interior samples."""
    t, V, Vd = result.data["t"], result.data["V"], result.data["Vdot_design"]
    dV = (V[2:] - V[:-2]) / (t[2:] - t[:-2])
    ref = Vd[1:-1]
    floor = 1e-9 * np.abs(Vd).max()
    return np.abs(dV - ref) / (np.abs(ref) + floor)


def run_text(write_scenario, text):
    return simulate(load_scenario(write_scenario(text)))


def lyapunov_rate_at_states(controller, states):
    """(dV/dt, Vdot_design) of ``controller`` at each (t, x, u, u_dot) in ``states``.

    dV/dt is taken by AD along the *plant's* flow: x' from the model's forward dynamics (the ABA of
    aeromanip.model.aba, not the CoM form (32) the law is built on) under the law's own tau, and
    u'' from the law. Only states where every run-time check passes are kept.
    """
    import casadi as ca

    from aeromanip.lie import hat
    from aeromanip.sim.plant import StateLayout

    model, law = controller.model, controller.law
    L = StateLayout(model.n)
    t, x, u, ud = ca.SX.sym("t"), ca.SX.sym("x", L.size), ca.SX.sym("u"), ca.SX.sym("ud")
    out = dict(zip(law.name_out(), law(t, x, u, ud, controller.reference.values, ca.DM.zeros(0))))
    _, R, r, xi = L.split(x)
    xdot = ca.vertcat(R @ xi[3:6], ca.vec(R @ hat(xi[0:3])), xi[6:],
                      model.f_forward_dynamics(R, r, xi, u, out["tau"]))
    z, zdot = ca.vertcat(x, u, ud), ca.vertcat(xdot, ud, out["uddot"])
    dV = ca.jacobian(out["V"], t) + ca.jtimes(out["V"], z, zdot)
    f = ca.Function("rates", [t, x, u, ud], [dV, out["Vdot_design"], ca.mmin(out["margins"])])
    got = []
    for s in states:
        dv, vd, margin = (float(v) for v in f(*s))
        if margin > 0:
            got.append((dv, vd))
    return np.array(got)


def random_states(model, n_states, seed=0, tilt=0.6):
    """(t, x, u, u_dot) near hover with moderate attitude, joint and velocity offsets."""
    import casadi as ca

    from aeromanip.lie.so3 import exp
    from aeromanip.sim.plant import StateLayout

    rng = np.random.default_rng(seed)
    L = StateLayout(model.n)
    mg = model.total_mass * model.gravity
    states = []
    for _ in range(n_states):
        R = np.array(exp(ca.DM(rng.uniform(-tilt, tilt, 3))))
        x = L.join(rng.normal(size=3) * 0.3, R, rng.uniform(-0.8, 0.8, model.n), rng.normal(size=model.nv) * 0.5)
        states.append((rng.uniform(0.0, 4.0), x, mg * rng.uniform(0.7, 1.3), rng.normal() * 2))
    return states
