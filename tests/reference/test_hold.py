"""Held references: a constant value whose derivatives are exact zeros, folded out of the laws."""

import casadi as ca
import numpy as np
import pytest

from aeromanip.errors import ArgumentError
from aeromanip.reference import Hold, MinSnap


def test_a_hold_is_its_value_at_every_time_with_zero_derivatives():
    hold = Hold([0.3, -1.2])
    t = ca.SX.sym("t")
    e = hold.expr(t)
    assert hold.points.shape == (1, 2) and hold.times.size == 0
    for tt in (-5.0, 0.0, 0.7, 1e4):
        np.testing.assert_array_equal(np.array(ca.Function("v", [t], [e])(tt)).ravel(), [0.3, -1.2])
    d = ca.jacobian(e, t)
    assert d.is_zero() or ca.Function("d", [t], [d])(1.0).is_zero()
    P = ca.SX.sym("P", 1, 2)  # the held value is a parameter, as a spline's waypoints
    assert ca.is_equal(hold.expr(t, P), P[0, :].T)


def test_bad_held_values_are_refused_naming_the_reference():
    with pytest.raises(ArgumentError, match="^yaw: a held value must be finite"):
        Hold([np.nan], "yaw")
    with pytest.raises(ArgumentError, match=r"^joints: points must be \(1, 2\), got \(2, 2\)"):
        Hold([0.0, 0.0], "joints").expr(ca.SX.sym("t"), ca.SX.sym("P", 2, 2))


@pytest.mark.parametrize("kind", ["geometric", "euler"])
def test_a_law_on_a_hold_equals_the_law_on_a_spline_through_equal_points_with_fewer_operations(kind):
    """The jet of a Hold is its value alone (its derivatives are zeros in the law, not inputs);
    the law built on it gives the outputs of the law on a minimum-snap spline through two equal
    points (whose derivatives are zero up to round-off) and has fewer operations."""
    from aeromanip.control import make_controller
    from aeromanip.control.core import Reference, ReferenceJet
    from aeromanip.model.presets import hexrotor_arm
    from aeromanip.model.state import StateLayout

    model = hexrotor_arm()
    com = MinSnap([0.0, 2.0], [[0, 0, 0], [0.5, 0.2, 0.3]])
    joints = MinSnap([0.0, 2.0], [np.zeros(2), [0.3, -0.3]])
    held = Reference(com, Hold([0.4], "yaw"), joints)
    spline = Reference(com, MinSnap([0.0, 1.0], [[0.4], [0.4]], "yaw"), joints)
    jet = ReferenceJet(held)
    assert jet.symbol.numel() == ReferenceJet(spline).symbol.numel() - 2  # the yaw's two derivatives
    np.testing.assert_array_equal(jet.part(np.zeros(jet.symbol.numel()), "yaw", 2), [0.0])
    a, b = (make_controller(model, ref, kind, "cay") for ref in (held, spline))
    assert a.jet_law.n_instructions() < b.jet_law.n_instructions()
    rng = np.random.default_rng(5)
    for t in (0.3, 0.9, 1.6):
        R, _ = np.linalg.qr(np.eye(3) + 0.2 * rng.standard_normal((3, 3)))
        x = StateLayout(model.n).join(rng.uniform(-0.1, 0.1, 3), R * np.sign(np.linalg.det(R)),
                                      rng.uniform(-0.2, 0.2, 2), rng.uniform(-0.2, 0.2, model.nv))
        u = model.total_mass * model.gravity * rng.uniform(0.9, 1.1)
        outs = [c.law(t, x, u, 0.1, ref.values, ca.DM.zeros(0, 1)) for c, ref in ((a, held), (b, spline))]
        for name, p, q in zip(a.law.name_out(), *outs):
            p, q = np.array(p), np.array(q)
            np.testing.assert_allclose(p, q, rtol=1e-10, atol=1e-10 * (1 + np.abs(q).max(initial=0)), err_msg=name)
