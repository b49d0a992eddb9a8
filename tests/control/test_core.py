"""The symbolic flow of the controllers: total derivatives along it, and the no-input guard."""

import casadi as ca
import numpy as np
import pytest

from aeromanip.control.core import Flow


def _flow():
    t, p, v, u, ud, W = (ca.SX.sym(k) for k in ("t", "p", "v", "u", "ud", "W"))
    return Flow(t, [(p, v), (v, -p + u), (u, ud), (ud, W)], W), (t, p, v, u, ud, W)


def test_total_derivative_matches_finite_differences_along_the_flow():
    flow, (t, p, v, u, ud, W) = _flow()
    expr = ca.sin(t) * p * u + v**2
    d = ca.Function("d", [t, flow.X], [flow.d(expr)])
    f = ca.Function("f", [t, flow.X], [expr])
    x = np.array([0.3, -0.2, 1.5, 0.7])  # (p, v, u, ud)
    rate = np.array([x[1], -x[0] + x[2], x[3], 0.0])  # W = 0 does not enter d(expr)
    h = 1e-6
    fd = (float(f(0.4 + h, x + h * rate)) - float(f(0.4 - h, x - h * rate))) / (2 * h)
    assert float(d(0.4, x)) == pytest.approx(fd, rel=1e-8)


def test_derivatives_of_desired_quantities_must_not_depend_on_the_inputs():
    """docs/ERRATA.md §10: the laws stay explicit, so Flow.d refuses an input-dependent result."""
    flow, (t, p, v, u, ud, W) = _flow()
    with pytest.raises(RuntimeError, match="depends on the inputs"):
        flow.d(ud * p)  # d/dt(ud) = W
    assert ca.depends_on(flow.d(ud * p, allow_inputs=True), W)
    assert not ca.depends_on(flow.d(u * p), W)


def test_frozen_values_are_constants_along_the_flow_until_bound():
    """Flow.freeze: d treats the symbol as a constant; bind puts the value back (also a value
    that holds an earlier frozen symbol), after which the expression is the unfrozen one."""
    flow, (t, p, v, u, _, _) = _flow()
    a = flow.freeze(p * u)
    b = flow.freeze(a + ca.sin(t))
    expr = a * b * v
    d, value = flow.bind(flow.d(expr), expr)
    x = np.array([0.3, -0.2, 1.5, 0.7])
    f = ca.Function("f", [t, flow.X], [d, value])
    pu = x[0] * x[2]
    dv = -x[0] + x[2]  # v' along the flow
    got_d, got_value = (float(o) for o in f(0.4, x))
    assert got_value == pytest.approx(pu * (pu + np.sin(0.4)) * x[1], rel=1e-14)
    assert got_d == pytest.approx(pu * (pu + np.sin(0.4)) * dv, rel=1e-14)  # a, b held: only v moves
    assert not ca.depends_on(ca.vertcat(d, value), ca.vertcat(a, b))
