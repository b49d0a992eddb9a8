"""CoM + tip tracking (§5): IK solutions, branch continuity, reach checks, the shipped manoeuvre."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from aeromanip.control.tip import PlanarTwoLinkIK, TipError
from aeromanip.experiment import ControllerSpec, ScenarioError, build, load_scenario, shipped_scenario, simulate
from aeromanip.viz.frames import reach_clearance
from conftest import lyapunov_rate_error


@pytest.fixture(scope="module")
def ik(hexrotor):
    return PlanarTwoLinkIK.from_model(hexrotor, "tip")


def test_effective_lengths_are_errata_9(hexrotor, ik):
    m, m1, m2, l1, l2 = hexrotor.total_mass, 0.2, 0.2, 0.3, 0.3
    assert ik.L1 == pytest.approx(l1 * (1 - (m1 / 2 + m2) / m), abs=1e-15)
    assert ik.L2 == pytest.approx(l2 * (1 - m2 / (2 * m)), abs=1e-15)


def test_all_four_solutions_reproduce_the_tip(hexrotor, ik):
    """FK round trip with the full model: x_d + R_d (t(r_d) - c(r_d)) = y_d, and R_d e3 = b_d/|b_d|."""
    b, w = ca.SX.sym("b", 3), ca.SX.sym("w", 3)
    fns = {
        (s, e): ca.Function("ik", [b, w], list(ik.solve(b, w, s, e)[:2])) for s in (1.0, -1.0) for e in (1.0, -1.0)
    }
    rng = np.random.default_rng(0)
    lo, hi = ik.reach
    for _ in range(50):
        b_d = rng.normal(size=3) + [0, 0, 15]
        direction = rng.normal(size=3)
        wv = direction / np.linalg.norm(direction) * rng.uniform(lo, hi)
        x_d = rng.normal(size=3)
        sols = []
        for key, f in fns.items():
            R_d, r_d = (np.array(v) for v in f(b_d, wv))
            r_d = r_d.ravel()
            tip = x_d + R_d @ (hexrotor.frame_pose("tip", r_d)[:3, 3] - hexrotor.com(r_d))
            np.testing.assert_allclose(tip, x_d + wv, atol=1e-12)
            np.testing.assert_allclose(R_d[:, 2], b_d / np.linalg.norm(b_d), atol=1e-14)
            np.testing.assert_allclose(R_d.T @ R_d, np.eye(3), atol=1e-14)
            sols.append(np.r_[R_d.ravel(), r_d])
        # four distinct solutions
        assert min(np.abs(a - b).max() for i, a in enumerate(sols) for b in sols[i + 1 :]) > 1e-6


def test_non_planar_arm_is_rejected(quadrotor):
    with pytest.raises(TipError, match="needs a planar two-link arm; the model has 3 joints"):
        PlanarTwoLinkIK.from_model(quadrotor, "tip")


def test_unreachable_target_stops_before_simulation(tmp_path):
    text = shipped_scenario("reach").read_text().replace("[2.49, 0.0, 0.35]", "[2.9, 0.0, 0.35]")
    path = tmp_path / "far.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=r"reference.tip_points: t = \d\.\d{4} s: the tip target is 0\.\d{4} m from the CoM target, beyond the arm's reach 0\.5363 m"):
        build(load_scenario(path))


@pytest.fixture(scope="module", params=["geometric", "euler"])
def reach_result(request):
    sc = replace(load_scenario(shipped_scenario("reach")), controller=ControllerSpec(kind=request.param))
    return build(sc), simulate(sc)


def test_shipped_manoeuvre_tracks_com_and_tip(reach_result):
    sc, res = reach_result
    s = res.summary
    assert s["final_tip_error_m"] < 1e-3 and s["final_com_error_m"] < 1e-3
    assert s["peak_tilt_rad"] >= np.deg2rad(30)
    assert reach_clearance(sc.model, res) >= 0.2
    span = sc.reference.tip.times[-1] - sc.reference.tip.times[0]
    assert span <= 3.0
    # the Lyapunov identity holds with R_d, r_d depending on the state (docs/ERRATA.md §10)
    assert np.all(np.diff(res.data["V"]) <= 1e-12 * res.data["V"][0])
    assert lyapunov_rate_error(res).max() < 1e-3


def test_branch_is_continuous(reach_result):
    sc, res = reach_result
    for j in sc.model.joint_names:
        jumps = np.abs(np.diff(res.data[f"r_ref_{j}"]))
        assert jumps.max() < 0.02  # rad per 1 ms sample: no branch switch


def test_branch_signs_are_selectable(tmp_path):
    base = shipped_scenario("reach").read_text()
    sc_auto = build(load_scenario(shipped_scenario("reach")))
    path = tmp_path / "other.toml"
    path.write_text(base.replace("[reference]", "[reference]\nelbow_sign = 1\nc2_sign = -1"))
    sc = build(load_scenario(path))
    assert sc.branch == (-1.0, 1.0) != sc_auto.branch
    path.write_text(base.replace("[reference]", "[reference]\nelbow_sign = 2"))
    with pytest.raises(ScenarioError, match=r"reference.elbow_sign: must be 1, -1 or \"auto\""):
        load_scenario(path)


def test_an_arm_written_to_four_decimals_takes_the_closed_form(hexrotor, ik, tmp_path):
    """The preset's arm with its shoulder frame turned by rpy = 0 0 3.1416 and its axes flipped: the
    same arm to 7e-6 rad, read as written (not snapped to pi), is detected as planar within
    PLANAR_TOL; the closed form's tip misses by less than that, and not by nothing."""
    from importlib.resources import files

    from aeromanip.control.tip import PLANAR_TOL
    from aeromanip.model import load_urdf

    text = (files("aeromanip.model") / "data" / "hexrotor_arm.urdf").read_text()
    shoulder, elbow = text.index('<joint name="shoulder"'), text.index('<joint name="elbow"')
    turned = (text[:shoulder] + text[shoulder:elbow].replace('rpy="0 0 0"', 'rpy="0 0 3.1416"')
              .replace('<axis xyz="0 1 0"/>', '<axis xyz="0 -1 0"/>')
              + text[elbow:].replace('<axis xyz="0 1 0"/>', '<axis xyz="0 -1 0"/>', 1))
    path = tmp_path / "turned.urdf"
    path.write_text(turned)
    model = load_urdf(path)
    R = model.description.joints[[j.name for j in model.description.joints].index("shoulder")].origin[:3, :3]
    np.testing.assert_allclose(R[:2, :2], [[np.cos(3.1416), -np.sin(3.1416)], [np.sin(3.1416), np.cos(3.1416)]], atol=1e-16)
    turned_ik = PlanarTwoLinkIK.from_model(model, "tip")
    assert turned_ik.L1 == pytest.approx(ik.L1, abs=1e-9) and turned_ik.L2 == pytest.approx(ik.L2, abs=1e-9)
    b, w = ca.SX.sym("b", 3), ca.SX.sym("w", 3)
    solve = ca.Function("ik", [b, w], list(turned_ik.solve(b, w, 1.0, 1.0)[:2]))
    b_d, wv = np.array([0.3, -0.2, 15.0]), np.array([0.2, 0.1, -0.4])
    R_d, r_d = (np.array(v) for v in solve(b_d, wv))
    miss = np.linalg.norm(R_d @ (model.frame_pose("tip", r_d.ravel())[:3, 3] - model.com(r_d.ravel())) - wv)
    assert 1e-9 < miss < PLANAR_TOL * (ik.L1 + ik.L2)
