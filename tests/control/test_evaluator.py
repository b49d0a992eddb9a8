"""The fast evaluator returns what the law function returns."""

import numpy as np
import pytest

from aeromanip.control import LAW_OUTPUTS, Reference, make_controller
from aeromanip.reference import Hold, MinSnap
from aeromanip.sim.plant import StateLayout


@pytest.mark.parametrize("estimate", [(), ("force", "torque")])
def test_evaluator_matches_the_law(hexrotor, estimate):
    ref = Reference(MinSnap([0, 2], [[0, 0, 0], [0.5, 0.2, 0.3]]), Hold([0.0]), Hold([0.0, 0.0]))
    c = make_controller(hexrotor, ref, estimate=estimate)
    L = StateLayout(hexrotor.n)
    rng = np.random.default_rng(0)
    ev = c.evaluator()
    for _ in range(5):
        x = L.join(rng.normal(size=3), np.eye(3), rng.normal(size=2) * 0.3, rng.normal(size=8) * 0.3)
        t, u, ud = rng.uniform(0, 2), rng.uniform(15, 20), rng.normal()
        obs = np.array(c.observer_start(x)).ravel() + rng.normal(size=c.law.nnz_in(5))
        expected = [np.array(v).ravel() for v in c.law(t, x, u, ud, ref.values, obs)]
        got = ev(t, x, u, ud, obs)
        for name, e in zip(LAW_OUTPUTS, expected, strict=True):
            np.testing.assert_allclose(got[name], e, rtol=1e-14, atol=1e-14)
        assert abs(c(t, x, u, ud, obs)["V"] - expected[2][0]) <= 1e-12 * abs(expected[2][0])
    if estimate:
        with pytest.raises(TypeError, match="pass its observer states obs"):
            ev(0.0, x, u, ud)
