"""The fast evaluator returns what the law function returns."""

import numpy as np

from aeromanip.control import LAW_OUTPUTS, Reference, make_controller
from aeromanip.reference import MinSnap
from aeromanip.sim.plant import StateLayout


def test_evaluator_matches_the_law(hexrotor):
    ref = Reference(MinSnap([0, 2], [[0, 0, 0], [0.5, 0.2, 0.3]]), MinSnap.hold([0.0]), MinSnap.hold([0.0, 0.0]))
    c = make_controller(hexrotor, ref)
    L = StateLayout(hexrotor.n)
    rng = np.random.default_rng(0)
    ev = c.evaluator()
    for _ in range(5):
        x = L.join(rng.normal(size=3), np.eye(3), rng.normal(size=2) * 0.3, rng.normal(size=8) * 0.3)
        t, u, ud = rng.uniform(0, 2), rng.uniform(15, 20), rng.normal()
        expected = [np.array(v).ravel() for v in c.law(t, x, u, ud, ref.values)]
        got = ev(t, x, u, ud)
        for name, e in zip(LAW_OUTPUTS, expected):
            np.testing.assert_allclose(got[name], e, rtol=1e-14, atol=1e-14)
        assert abs(c(t, x, u, ud)["V"] - expected[2][0]) <= 1e-12 * abs(expected[2][0])
