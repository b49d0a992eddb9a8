"""Zero-order hold, gains (P, Q of docs/ERRATA.md §6) and the hand formula (23) against AD."""

import casadi as ca
import numpy as np
import pytest

from aeromanip.control import GainError, Gains
from conftest import example_text, run_text


def test_zero_order_hold_still_tracks(write_scenario):
    text = example_text().replace("dt = 0.001", "dt = 0.001\ncontrol_dt = 0.002")
    res = run_text(write_scenario, text)
    assert res.summary["final_com_error_m"] < 1e-3
    assert res.summary["final_joint_error_rad"] < 1e-3
    assert np.allclose(np.diff(res.data["t"]), 0.002)


def test_default_gains_make_P_and_Q_positive_definite(hexrotor):
    g = Gains.build(hexrotor)
    assert np.linalg.eigvalsh(g.P)[0] > 0 and np.linalg.eigvalsh(g.Q)[0] > 0
    # docs/ERRATA.md §6: Q = [[2 eps Kp, eps Kd], [eps Kd, 2 (Kd - eps m I)]]
    m, e, Kp, Kd = hexrotor.total_mass, g.eps, np.diag(g.kp), np.diag(g.kd)
    expected = np.block([[2 * e * Kp, e * Kd], [e * Kd, 2 * (Kd - e * m * np.eye(3))]])
    np.testing.assert_allclose(g.Q, expected, atol=1e-12)


@pytest.mark.parametrize(
    "given,msg",
    [
        (dict(eps=50.0), r"controller.gains.eps = 50: P is not positive definite"),
        (dict(kp=-1.0), r"controller.gains.kp: every entry must be positive"),
        (dict(k1=[1, 2]), r"controller.gains.k1: expected a number or a list of 6"),
        (dict(kq=1.0), r"controller.gains.kq: unknown gain"),
    ],
)
def test_bad_gains_are_named(hexrotor, given, msg):
    with pytest.raises(GainError, match=msg):
        Gains.build(hexrotor, **given)


def test_corrected_23_matches_AD_and_printed_does_not():
    """b'' = u'' b/u + 2 u' C (a', b') + u C (a'', b'') + u F (a'^2, a'b', b'^2) with the C, F of docs/ERRATA.md §11."""
    from aeromanip.dynamics.euler import rot_xyz

    a, b, u = ca.SX.sym("a"), ca.SX.sym("b"), ca.SX.sym("u")
    x = ca.vertcat(a, b, u)
    xd, xdd = ca.SX.sym("xd", 3), ca.SX.sym("xdd", 3)
    bvec = rot_xyz(ca.vertcat(a, b, 0)) @ ca.DM([0, 0, 1]) * u
    bd = ca.jtimes(bvec, x, xd)
    bdd = ca.jtimes(bd, x, xd) + ca.jtimes(bvec, x, xdd)
    f_ad = ca.Function("ad", [x, xd, xdd], [bdd])

    def formula(vals, printed):
        (a, b, u), (ad, bd_, ud), (add, bdd_, udd) = vals
        sa, ca_, sb, cb = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
        C = np.array([[0, -sb if printed else cb], [-ca_ * cb, sa * sb], [-sa * cb, -ca_ * sb]])
        F = np.array([[0, 0, -cb if printed else -sb], [sa * cb, 2 * ca_ * sb, sa * cb], [-ca_ * cb, 2 * sa * sb, -ca_ * cb]])
        bu = np.array([sb, -cb * sa, ca_ * cb])
        scale = 1.0 if printed else u  # printed (23) omits the factor u on F
        return udd * bu + 2 * ud * C @ [ad, bd_] + u * C @ [add, bdd_] + scale * F @ [ad**2, ad * bd_, bd_**2]

    rng = np.random.default_rng(0)
    worst = {True: 0.0, False: 0.0}
    for _ in range(20):
        vals = rng.uniform(0.2, 1.2, (3, 3)) * [[1], [1], [1]]
        vals[0, 2] = rng.uniform(5, 20)
        ad = np.array(f_ad(vals[0], vals[1], vals[2])).ravel()
        for printed in (True, False):
            worst[printed] = max(worst[printed], np.abs(formula(vals, printed) - ad).max())
    assert worst[False] < 1e-10
    assert worst[True] > 1e-2
