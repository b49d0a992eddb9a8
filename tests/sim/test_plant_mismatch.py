"""Plant != model (issue 11): the 5-joint Hextilt arm flown against a heavier base with a shifted
CoM and wind, a payload, its own joint losses and sensor noise, on the aeromanip and the MuJoCo
engine, with and without the disturbance observers (docs/ESTIMATION.md).

Observer gains: ko = 20 /s (twice the default: the payload's weight is rejected within the 2 s the
test allows, while velocity noise passes into the force estimate only as ko m ~ 35 N s/m) and
ki = 300 /s: a lagging torque estimate of a joint's viscous damping c acts as an extra inertia c/ki,
and the arm's links are light (c/I up to ~4000 /s), so the torque observer must be fast; ki dt = 0.6
at 2 ms is well inside RK4's bound (2.8) and the explicit Euler step of the flight controller's (2).
"""

import re
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from aeromanip import Error
from aeromanip.dynamics.com import com_map
from aeromanip.experiment import (
    ControllerSpec, ModelSpec, PayloadSpec, ReferenceSpec, SensorSpec, WindSpec, Waypoints, build,
)
from aeromanip.model.state import StateLayout
from disturbance_ref import lyapunov_rates_with_disturbance
from hextilt_plant import BASE, ENGINES, MISMATCH, TIP, URDF, scenario

def errors(result, joints):
    d = result.data
    com = np.sqrt(sum((d[f"com_{a}"] - d[f"com_ref_{a}"]) ** 2 for a in "xyz"))
    return com, np.abs(np.stack([d[f"r_{j}"] - d[f"r_ref_{j}"] for j in joints])).max(axis=0)


@pytest.mark.parametrize("engine", ENGINES)
def test_estimation_rejects_a_heavier_base_a_shifted_com_and_wind(engine):
    """Base +10 %, its CoM 1 cm off, 1 N of wind: the nominal law is left far off, the estimating
    law ends within 1 mm and 1e-3 rad; the true CoM keeps the offset no law can see."""
    nominal = build(scenario(engine, (), **MISMATCH)).run().summary
    assert nominal["final_com_error_m"] > 0.1 and nominal["final_joint_error_rad"] > 0.5
    exp = build(scenario(engine, **MISMATCH))
    s = exp.run().summary
    assert s["final_com_error_m"] <= 1e-3 and s["final_joint_error_rad"] <= 1e-3
    base = exp.plant.model.description.bodies[BASE].mass
    np.testing.assert_allclose(s["final_true_com_error_m"], base * 0.01 / exp.plant.model.total_mass, rtol=0.05)
    est = s["final_estimates"]  # the wind and the extra weight of the base, on the CoM
    np.testing.assert_allclose([est["d_x"], est["d_y"], est["d_z"]], [1.0, 0.0, -0.1 * base / 1.1 * 9.81], atol=1e-3)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_payload_picked_at_the_tip_is_rejected_within_two_seconds(engine):
    exp = build(scenario(engine))
    arm = exp.model.total_mass - exp.model.description.bodies[BASE].mass
    exp = build(scenario(engine, payload=(PayloadSpec(TIP, 0.2 * arm, 2.0),)))
    res = exp.run()
    com, joint = errors(res, exp.model.joint_names)
    t = res.data["t"]
    assert com[t < 2.0].max() < 1e-3 < com[t > 2.0].max()  # the pick-up kicks the CoM off
    assert com[-1] <= 1e-3 and joint[-1] <= 1e-3
    assert res.data["true_com_z"][-1] < res.data["com_z"][-1] - 1e-3  # the payload hangs below


RESOLVED_DT = 2.5e-4  # s: the step that resolves the light wrist's damping time constant I/c (~0.25 ms)


def test_the_nominal_law_leaves_the_joints_stuck_in_their_friction():
    """The URDF's damping (0.1 N m s) and Coulomb friction (0.1 N m) on every joint, applied by the
    plant at a step that resolves them: the nominal law's restoring torques (proportional to the
    light links' inertias) cannot overcome the friction."""
    s = build(replace(scenario(estimate=(), joint_friction=True), dt=RESOLVED_DT)).run().summary
    assert s["steady_joint_error_rad"] > 0.05


def compensating(sc):
    """``sc`` with the law cancelling the description's joint losses, at the resolved step."""
    return replace(sc, dt=RESOLVED_DT, controller=replace(sc.controller, joint_friction=True))


def scaled_losses(tmp_path, factor):
    """The Hextilt URDF with every joint's damping and friction multiplied by ``factor``."""
    text = re.sub(r'(damping|friction)="([^"]+)"', lambda m: f'{m[1]}="{float(m[2]) * factor!r}"', URDF.read_text())
    path = tmp_path / f"losses_x{factor}.urdf"
    path.write_text(text)
    return path


@pytest.mark.parametrize("engine", ENGINES)
def test_the_law_that_cancels_the_descriptions_losses_lets_the_joints_settle(engine):
    """[controller] joint_friction: damping cancelled, Coulomb friction pushed along the rates the
    design asks for; the joints settle where the nominal law leaves them stuck."""
    s = build(compensating(scenario(engine, estimate=(), joint_friction=True))).run().summary
    assert s["steady_joint_error_rad"] <= 1e-2 and s["final_com_error_m"] <= 1e-3


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("factor", [1.0, 1.5])
def test_with_estimation_the_joints_settle_against_larger_losses_than_described(tmp_path, engine, factor):
    """The plant's damping and friction are ``factor`` times the description's: the torque
    observer, whose model has the losses take the compensation, estimates what it leaves (the
    extra friction, or at rest the static friction beyond the push). (Without estimation the
    joints stay stuck in the extra friction; above the plant's, the compensated damping of a light
    link is a negative damping faster than any loop: docs/ESTIMATION.md §5.)"""
    sc = scenario(engine, joint_friction=True)
    sc = compensating(replace(sc, plant=replace(sc.plant, urdf=str(scaled_losses(tmp_path, factor)))))
    s = build(sc).run().summary
    assert s["steady_joint_error_rad"] <= 1e-2 and s["final_com_error_m"] <= 1e-3


def test_cancelling_the_damping_is_exact(tmp_path):
    """Damping alone (no Coulomb friction): the plant with its damping under the compensating law
    flies the same run as the lossless plant under the nominal law."""
    undamped = tmp_path / "damping_only.urdf"
    undamped.write_text(re.sub(r'friction="[^"]+"', 'friction="0.0"', URDF.read_text()))
    base = scenario(estimate=(), duration=2.0)
    base = replace(base, dt=RESOLVED_DT, model=replace(base.model, urdf=str(undamped)))
    lossless = build(base).run().data
    damped = build(replace(base, plant=replace(base.plant, joint_friction=True),
                           controller=replace(base.controller, joint_friction=True))).run().data
    assert np.abs(damped["rdot_flying_arm_5__j_link_4_link_5"]).max() > 0.05  # the joints move: the damping acts
    for name in ("com_x", "com_z", "qx", "r_flying_arm_5__j_base_link_link_1", "r_flying_arm_5__j_link_4_link_5", "rdot_flying_arm_5__j_link_2_link_3"):
        np.testing.assert_allclose(damped[name], lossless[name], rtol=0, atol=1e-9, err_msg=name)


def test_cancelling_losses_the_description_lacks_is_an_error():
    sc = replace(scenario(estimate=()), model=ModelSpec(preset="hexrotor-arm"), plant=None,
                 reference=ReferenceSpec(com=Waypoints((0.0, 2.0), ((0, 0, 0), (0.3, 0.1, 0.2)))),
                 controller=ControllerSpec(joint_friction=True))
    with pytest.raises(Error, match=r"controller\.joint_friction: .*no joint has damping or friction"):
        build(sc)


@pytest.mark.parametrize("engine", ENGINES)
def test_sensor_noise_keeps_the_run_bounded(engine):
    """1 mm, 0.5 deg, 1 cm/s, 1 deg/s (joints 0.5 deg, 1 deg/s): no check fires, the errors stay at
    the noise's scale, and the lift stays within 30 % of the weight."""
    noise = SensorSpec(position=1e-3, attitude=np.deg2rad(0.5), velocity=0.01, angular_rate=np.deg2rad(1.0),
                       joints=np.deg2rad(0.5), joint_rates=np.deg2rad(1.0), seed=3)
    exp = build(scenario(engine, sensors=noise, duration=2.0))
    res = exp.run()
    s = res.summary
    assert 1e-4 < s["rms_com_error_m"] < 1e-2 and s["max_joint_error_rad"] < 0.05
    weight = exp.model.total_mass * exp.model.gravity
    assert np.all(np.abs(res.data["u"] - weight) < 0.3 * weight)


def test_a_plant_that_is_the_model_changes_nothing():
    """No [plant]: the loop's plant is the law's model; a nominal [plant] (parametric) flies the same."""
    exp = build(replace(scenario(), plant=None))
    assert exp.plant is None and "true_com_x" not in exp.loop.names
    res = exp.run()
    assert res.summary["final_com_error_m"] < 1e-9
    nominal = build(scenario())
    assert nominal.loop.nplant > 0
    same = nominal.run().data
    for name in res.columns:
        np.testing.assert_allclose(same[name], res.data[name], rtol=0, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(same["true_com_x"], same["com_x"], rtol=0, atol=1e-12)


def test_lyapunov_identity_along_a_run_with_wind():
    """At loop states along a run of the compiled loop with 1 N of wind on the base (d = F on the
    CoM, d_tau = -S^T R^T F: ESTIMATION.md §1), estimates held: dV/dt along the true flow equals
    Vdot_design + (dV/dp_dot) d_tilde/m + (dV/dxi) M^{-1} d_tau_tilde (§4)."""
    exp = build(scenario(wind=WindSpec(force=(1.0, 0.0, 0.0)), gains={}))  # slow observers: large d_tilde
    c, loop, model = exp.controller, exp.loop, exp.model
    L, n, F = StateLayout(model.n), model.n, ca.DM([1.0, 0.0, 0.0])
    jets, fill = loop._jet_feed(c.reference.values[None, :], None)
    fill(0)  # the reference's jets over the first chunk
    jets = [j.T for j in jets]
    X_all, _ = loop._chunk().call([loop.loop_state(exp.initial_state()), np.arange(loop.chunk) * exp.scenario.dt, *jets])
    X_all, nx, states = np.array(X_all), L.size, []
    for k in range(10, 500, 40):
        Xk, tk = X_all[:, k], (k + 1) * exp.scenario.dt  # the state after step k
        o = dict(zip(c.law.name_out(), c.law(tk, Xk[:nx], Xk[nx], Xk[nx + 1], c.reference.values, Xk[nx + 2 : nx + 8 + n])))
        est = np.array(o["estimates"]).ravel()
        states.append((tk, Xk[:nx], Xk[nx], Xk[nx + 1], est[:3], est[3:]))

    def wind_torques(x):
        _, R, r, _ = L.split(x)
        return -com_map(model)(r).T @ (R.T @ F)

    rates = lyapunov_rates_with_disturbance(c, states, F, wind_torques)
    assert len(rates) == len(states)
    dV, design, corr = rates.T
    assert np.abs(corr).max() > 1e-2 * np.abs(design).max()  # the estimates are still converging here
    np.testing.assert_allclose(dV, design + corr, rtol=1e-8, atol=1e-8 * np.abs(design).max())


@pytest.mark.parametrize("kind", ["geometric", "euler"])
@pytest.mark.parametrize("tip", [False, True], ids=["joint reference", "general tip IK"])
def test_the_compensation_is_the_described_losses_along_the_rates_asked_for(kind, tip):
    """At a state off the reference: the compensating law's torques exceed the nominal law's by
    c r_dot + f tanh(Y_d / v) on the joints and nothing on the base, Y_d = r_d_dot - k1 (r - r_d)
    the joint rates asked for (with the tip IK, only bounded: |extra - c r_dot| <= f), and its
    ``losses`` output is minus that extra torque."""
    from aeromanip.control import make_controller
    from aeromanip.control.core import ReferenceJet
    from aeromanip.control.tipik import general_tip_targets
    from aeromanip.experiment import load_scenario, shipped_scenario

    if tip:  # the shipped reach-and-touch of the same arm, general IK
        exp = build(load_scenario(shipped_scenario("touch")))
        targets = general_tip_targets(exp.tip_ik, exp.reference)
    else:
        exp, targets = build(scenario(estimate=())), None
    model, ref, gains = exp.model, exp.reference, exp.gains
    plain, comp = (make_controller(model, ref, kind, "cay", gains, targets, joint_losses=j) for j in (False, True))
    rng = np.random.default_rng(7)
    n = model.n
    r, rdot = rng.uniform(-0.05, 0.05, n), rng.uniform(-0.02, 0.02, n)
    x = StateLayout(n).join([0.01, 0.0, 0.02], np.eye(3), r, np.r_[rng.uniform(-0.05, 0.05, 6), rdot])
    t, u = 1.0, model.total_mass * model.gravity
    a, b = (dict(zip(c.law.name_out(), c.law(t, x, u, 0.0, ref.values, ca.DM.zeros(0, 1)))) for c in (plain, comp))
    extra = np.array(b["tau"] - a["tau"]).ravel()
    c_, f_ = (np.array([getattr(j, k) for j in model.joints]) for k in ("damping", "friction"))
    np.testing.assert_allclose(extra[:3], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.array(b["losses"]).ravel(), -extra, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.array(a["losses"]).ravel(), 0.0, atol=0)
    if tip:
        assert np.all(np.abs(extra[3:] - c_ * rdot) <= f_ + 1e-12)
        return
    jet = np.array(comp.jet(t, ref.values)).ravel()
    part = ReferenceJet(ref).part
    r_d, rdot_d = np.asarray(part(jet, "joints", 0)), np.asarray(part(jet, "joints", 1))
    wanted = rdot_d - gains.k1[4:] * (r - r_d)
    np.testing.assert_allclose(extra[3:], c_ * rdot + f_ * np.tanh(wanted / gains.friction_velocity), rtol=1e-12, atol=1e-14)


def test_the_mujoco_engine_records_every_record_interval_over_the_whole_run():
    """record_dt on the MuJoCo engine: the run covers the whole duration, and its samples are the
    every-period run's, decimated."""
    sc = scenario("mujoco", estimate=(), duration=0.2, **MISMATCH)
    full = build(sc).run().data
    every = build(replace(sc, record_dt=0.02)).run().data
    np.testing.assert_allclose(every["t"], np.arange(11) * 0.02, atol=1e-12)
    for name in ("com_x", "qx", "r_flying_arm_5__j_link_4_link_5"):
        np.testing.assert_allclose(every[name], full[name][::10], rtol=0, atol=1e-12, err_msg=name)
