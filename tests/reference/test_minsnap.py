"""Minimum-snap references: interpolation, rest at the ends, C^6 at waypoints, optimality."""

import casadi as ca
import numpy as np
import pytest

from aeromanip.reference import MinSnap

TIMES = [0.0, 1.0, 2.5, 4.0]
POINTS = [[0, 0, 0], [0.5, 0.2, 0.3], [0.7, -0.1, 0.5], [1.0, 0.5, 0.3]]


def derivative_fns(ref, order):
    t = ca.SX.sym("t")
    e, out = ref.expr(t), []
    for _ in range(order + 1):
        out.append(ca.Function("d", [t], [e]))
        e = ca.jacobian(e, t)
    return [lambda x, f=f: np.array(f(x)).ravel() for f in out]


def test_interpolates_and_rests_at_ends():
    """Waypoints met; velocity to snap zero at the ends, so the held trajectory is C^4 there."""
    ref = MinSnap(TIMES, POINTS)
    d = derivative_fns(ref, 4)
    for ti, pi in zip(TIMES, POINTS):
        np.testing.assert_allclose(d[0](ti), pi, atol=1e-12)
    for t in (TIMES[0], TIMES[-1], -1.0, 5.0):
        for k in (1, 2, 3, 4):
            np.testing.assert_allclose(d[k](t), 0, atol=1e-10)
    np.testing.assert_allclose(d[0](-1.0), POINTS[0])
    np.testing.assert_allclose(d[0](9.0), POINTS[-1])


@pytest.mark.parametrize("k", range(7))
def test_continuous_to_sixth_order_at_interior_waypoints(k):
    ref = MinSnap(TIMES, POINTS)
    f = derivative_fns(ref, k)[k]
    for ti in TIMES[1:-1]:
        np.testing.assert_allclose(f(ti - 1e-9), f(ti + 1e-9), atol=1e-5 * (1 + np.abs(f(ti)).max()))


def snap_cost(ref, coeffs, samples=20000):
    """Integral of the squared snap over the waypoints' span, by the midpoint rule."""
    total = 0.0
    for s, (a, b) in enumerate(zip(ref.times[:-1], ref.times[1:])):
        tau = (np.arange(samples) + 0.5) / samples
        c4 = np.polynomial.polynomial.polyder(coeffs[s, :, 0], 4)
        total += np.sum(np.polynomial.polynomial.polyval(tau, c4) ** 2) * (b - a) / samples / (b - a) ** 8
    return total


def test_minimizes_snap_among_admissible_polynomials():
    """Every perturbation that keeps the constraints (null space of A) raises the snap integral."""
    ref = MinSnap(TIMES, [p[:1] for p in POINTS])
    A, b = ref.constraints()
    c0 = ref.coeffs
    np.testing.assert_allclose(A @ c0.reshape(-1, 1), b, atol=1e-9)
    J0 = snap_cost(ref, c0)
    null = np.linalg.svd(A)[2][A.shape[0] :]
    assert null.shape[0] > 0
    rng = np.random.default_rng(0)
    for _ in range(10):
        delta = (null.T @ rng.normal(size=null.shape[0])).reshape(c0.shape)
        for scale in (1e-3, 1e-1):
            assert snap_cost(ref, c0 + scale * delta) > J0


@pytest.mark.parametrize(
    "times,points,msg",
    [
        ([0.0], [[0, 0, 0]], "at least two times"),
        ([0.0, 1.0], [[0, 0, 0]], "2 times but 1 points"),
        ([0.0, 2.0, 2.0], [[0], [1], [2]], r"times must increase \(times\[1\] = 2.0 >= times\[2\] = 2.0\)"),
    ],
)
def test_bad_waypoints(times, points, msg):
    with pytest.raises(ValueError, match=msg):
        MinSnap(times, points, name="com")
