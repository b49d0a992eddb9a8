"""A sampled trajectory: through its samples, smooth to the derivatives the laws need, held outside."""

import casadi as ca
import numpy as np
import pytest

from aeromanip.reference import Sampled


def derivatives(spline, ts, order):
    """Values of the spline and its first ``order`` time derivatives (AD) at ts: list of (len(ts), d)."""
    t = ca.SX.sym("t")
    e, out = spline.expr(t), []
    for _ in range(order + 1):
        out.append(e)
        e = ca.jacobian(e, t)
    f = ca.Function("f", [t], out).map(len(ts))
    res = f.call([np.reshape(ts, (1, -1))])
    return [np.array(v).T for v in res]


def test_passes_through_samples_and_approximates_a_smooth_path_with_its_derivatives():
    ts = np.linspace(0.0, 4.0, 81)
    path = lambda t, k=0: np.c_[np.sin(t + k * np.pi / 2), np.cos(2 * t + k * np.pi / 2) * 2.0**k]  # noqa: E731
    s = Sampled(ts, path(ts), "p")
    d = derivatives(s, ts, 0)[0]
    np.testing.assert_allclose(d, path(ts), atol=1e-12)
    mid = np.linspace(0.5, 3.5, 37)
    for k, value in enumerate(derivatives(s, mid, 4)):
        # a degree-7 spline at h = 0.05: interpolation error far below the k-th derivative's size
        assert np.abs(value - path(mid, k)).max() < 10.0 ** (2 * k - 10), k


def test_derivatives_are_continuous_across_samples_and_the_ends_hold():
    ts = np.linspace(0.0, 1.0, 12)
    vals = np.c_[ts**3 * (1 - ts) ** 3]
    s = Sampled(ts, vals, "q")
    eps = 1e-7
    left, right = derivatives(s, ts[3:9] - eps, 6), derivatives(s, ts[3:9] + eps, 6)
    for k in range(6):  # C^6: derivatives 0..5 continuous to O(eps)
        assert np.abs(left[k] - right[k]).max() < 1e-3 * max(1.0, np.abs(left[k]).max()), k
    before, after = derivatives(s, [-1.0], 1), derivatives(s, [2.0], 1)
    assert before[0][0, 0] == pytest.approx(vals[0, 0]) and after[0][0, 0] == pytest.approx(vals[-1, 0])
    assert before[1][0, 0] == 0.0 and after[1][0, 0] == 0.0


@pytest.mark.parametrize(
    "times,values,msg",
    [
        (np.arange(5.0), np.zeros(5), "needs at least 8 samples"),
        (np.r_[np.arange(8.0)[:-1], 3.0], np.zeros(8), r"times must increase \(times\[6\] = 6.0 >= times\[7\] = 3.0\)"),
        (np.arange(8.0), np.r_[np.zeros(7), np.nan], "must be finite"),
        (np.arange(8.0), np.zeros(7), "8 times but 7 samples"),
    ],
)
def test_bad_samples_are_named(times, values, msg):
    with pytest.raises(ValueError, match=msg):
        Sampled(times, values, "com")
