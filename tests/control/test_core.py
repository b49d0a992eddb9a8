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


def _laws_on_splines_and_on_jet(build_law, reference):
    """(law outputs as a function of (coordinates, waypoint values), the same built on the jet,
    as a function of (coordinates, jet)); ``build_law()`` returns (flow, symbols, Law)."""
    from aeromanip.control import LAW_FIELDS

    def outputs(law):
        return [getattr(law, k) for k in LAW_FIELDS] + [ca.vec(law.attitude_ref)]

    _, sym, law = build_law()
    on_splines = ca.Function("splines", [*sym.values(), reference.symbol], outputs(law))
    with reference.on_jet() as jet:
        _, sym_j, law_j = build_law()
    on_jet = ca.Function("jet", [*sym_j.values(), jet.symbol], outputs(law_j))
    return on_splines, on_jet, jet.function(), sym


@pytest.mark.parametrize("kind, tip", [("geometric", None), ("euler", None), ("geometric", "closed form"),
                                       ("euler", "closed form"), ("geometric", "general")])
def test_a_law_on_the_reference_jet_equals_the_law_on_its_splines(kind, tip):
    """The jet (the reference and its derivatives by AD of the splines alone) gives the law the
    same outputs, to round-off, as differentiating the splines along the flow inside the law."""
    from aeromanip.control.euler import euler_law
    from aeromanip.control.geometric import geometric_law
    from aeromanip.control.tip import tip_targets
    from aeromanip.control.tipik import TipIK, general_tip_targets
    from aeromanip.experiment import build, load_scenario, shipped_scenario

    exp = build(load_scenario(shipped_scenario("reach")))
    model, ref, gains = exp.model, exp.reference, exp.gains
    targets = None
    if tip == "closed form":
        targets = tip_targets(exp.tip_ik, ref, *exp.branch)
    elif tip == "general":
        targets = general_tip_targets(TipIK.from_model(model, "tip"), ref)
    if kind == "geometric":
        def build_law():
            return geometric_law(model, ref, gains, "cay", targets)
    else:
        def build_law():
            return euler_law(model, ref, gains, targets)
    on_splines, on_jet, jet, sym = _laws_on_splines_and_on_jet(build_law, ref)
    rng = np.random.default_rng(3)
    for t in (0.5, 1.3, 1.9, 2.4, 3.0):
        args = [rng.uniform(-0.2, 0.2, s.shape) for s in sym.values()]
        names = list(sym)
        args[names.index("t")] = t
        args[names.index("u")] = model.total_mass * model.gravity * rng.uniform(0.9, 1.1)
        if "R" in sym:
            R, _ = np.linalg.qr(np.eye(3) + 0.2 * rng.standard_normal((3, 3)))
            args[names.index("R")] = R * np.sign(np.linalg.det(R))
        a = on_splines(*args, ref.values)
        b = on_jet(*args, jet(t, ref.values))
        for x, y in zip(a, b):
            x, y = np.array(x), np.array(y)
            np.testing.assert_allclose(y, x, rtol=1e-11, atol=1e-11 * (1 + np.abs(x).max()))


def test_a_law_that_needs_more_derivatives_than_the_jet_holds_is_refused():
    """The derivatives past the jet's orders are inputs of the flow: needing one is an error."""
    from aeromanip.control.core import JET_ORDERS, Reference
    from aeromanip.reference import Hold, MinSnap

    ref = Reference(MinSnap([0.0, 1.0], [[0, 0, 0], [1, 0, 0]]), Hold([0.0]), Hold([0.0]))
    t, p = ca.SX.sym("t"), ca.SX.sym("p")
    with ref.on_jet() as jet:
        flow = Flow(t, [(p, ca.SX(0))], ca.SX.zeros(0, 1))
        expr = ref.com_expr(t)
        for _ in range(JET_ORDERS["com"]):
            expr = flow.d(expr)
        assert ca.is_equal(expr, jet.symbols["com"][-1])
        with pytest.raises(RuntimeError, match="depends on the inputs"):
            flow.d(expr)
