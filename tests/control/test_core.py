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
