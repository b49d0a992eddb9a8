"""Minimum-snap piecewise polynomials through waypoints, rest to rest, as CasADi functions of t.

Each segment is a polynomial of degree 9 in normalized time; the coefficients minimize the
integral of the squared snap subject to: the waypoints, velocity, acceleration, jerk and snap
zero at both ends (so the trajectory is C^4 also where it starts and stops holding), and
continuity of derivatives 1 to 6 at interior waypoints. The equality-constrained quadratic
program is one linear (KKT) solve in numpy, at the edge. Before the first time and after the
last the trajectory holds the end points. Time derivatives come from CasADi AD.
"""

from __future__ import annotations

from math import factorial

import casadi as ca
import numpy as np

from aeromanip.errors import ArgumentError

_DEG = 9
_NC = _DEG + 1
_REST = 4  # derivatives 1.._REST vanish at both ends
_SMOOTH = 6  # derivatives 1.._SMOOTH are continuous at interior waypoints


def _dpoly_row(k: int, tau: float) -> np.ndarray:
    """Row of d^k/dtau^k of sum_j c_j tau^j at tau."""
    row = np.zeros(_NC)
    for j in range(k, _NC):
        row[j] = factorial(j) / factorial(j - k) * tau ** (j - k)
    return row


class MinSnap:
    """Minimum-snap spline through ``points`` (m x d) at increasing ``times`` (m,), in seconds.

    ``expr(t)`` gives the d-vector value as a CasADi expression of the scalar t. The coefficients
    are linear in the points (``K``, fixed by the times), so ``expr(t, P)`` also takes the points
    as a CasADi matrix, e.g. symbols: a compiled loop then serves any points at these times.
    """

    def __init__(self, times, points, name: str = "reference"):
        times = np.asarray(times, float).ravel()
        points = np.asarray(points, float)
        if points.ndim == 1:
            points = points[:, None]
        if len(times) < 2:
            raise ArgumentError(f"{name}: needs at least two times, got {len(times)}")
        if points.shape[0] != len(times):
            raise ArgumentError(f"{name}: {len(times)} times but {points.shape[0]} points")
        if np.any(np.diff(times) <= 0):
            k = int(np.argmax(np.diff(times) <= 0))
            raise ArgumentError(f"{name}: times must increase (times[{k}] = {times[k]} >= times[{k + 1}] = {times[k + 1]})")
        if not np.all(np.isfinite(points)):
            raise ArgumentError(f"{name}: points must be finite")
        self.times, self.points, self.name = times, points, name
        self.K = self._solve()  # (segments * 10) x m: coefficients in tau = (t - t_i)/h_i from the points
        self.coeffs = (self.K @ points).reshape(len(times) - 1, _NC, -1)

    def constraints(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear constraints ``A c = b`` on the stacked coefficients (segments x 10, points' width)."""
        S, h = len(self.times) - 1, np.diff(self.times)
        rows, rhs = [], []

        def constraint(terms, value):
            row = np.zeros(_NC * S)
            for seg, k, tau, scale in terms:
                row[_NC * seg : _NC * (seg + 1)] += scale * _dpoly_row(k, tau) / h[seg] ** k
            rows.append(row)
            rhs.append(value)

        d = self.points.shape[1]
        zero = np.zeros(d)
        for s in range(S):
            constraint([(s, 0, 0.0, 1.0)], self.points[s])
            constraint([(s, 0, 1.0, 1.0)], self.points[s + 1])
        # (value rows come first: 2 per segment, the start and end points of segment s)
        for k in range(1, _REST + 1):
            constraint([(0, k, 0.0, 1.0)], zero)
            constraint([(S - 1, k, 1.0, 1.0)], zero)
        for s in range(S - 1):
            for k in range(1, _SMOOTH + 1):
                constraint([(s, k, 1.0, 1.0), (s + 1, k, 0.0, -1.0)], zero)
        return np.array(rows), np.array(rhs)

    def _solve(self) -> np.ndarray:
        S, h = len(self.times) - 1, np.diff(self.times)
        m = len(self.times)
        A, _ = self.constraints()
        E = np.zeros((A.shape[0], m))  # right-hand side = E @ points
        for s in range(S):
            E[2 * s, s] = E[2 * s + 1, s + 1] = 1.0
        # cost: sum over segments of int_0^h (d^4 p/dt^4)^2 dt, in normalized time
        H = np.zeros((_NC * S, _NC * S))
        for s in range(S):
            for i in range(4, _NC):
                for j in range(4, _NC):
                    ci = factorial(i) / factorial(i - 4)
                    cj = factorial(j) / factorial(j - 4)
                    H[_NC * s + i, _NC * s + j] = ci * cj / (i + j - 7) / h[s] ** 7
        nc = A.shape[0]
        KKT = np.block([[H, A.T], [A, np.zeros((nc, nc))]])
        sol = np.linalg.solve(KKT, np.vstack([np.zeros((_NC * S, m)), E]))
        return sol[: _NC * S]

    def expr(self, t, points=None):
        """Value at time t (CasADi scalar) as a column vector; ``points`` (m x d) default to the given."""
        S = len(self.times) - 1
        P = ca.DM(self.points) if points is None else points
        if P.shape != self.points.shape:
            raise ArgumentError(f"{self.name}: points must be {self.points.shape}, got {P.shape}")
        if self.points.shape[1] == 0:
            return ca.DM.zeros(0, 1)

        out = P[-1, :].T
        for s in reversed(range(S)):
            t0, h = self.times[s], self.times[s + 1] - self.times[s]
            tau = (t - t0) / h
            # the value is linear in the points: weigh them by their basis polynomials at tau (Horner,
            # numeric coefficients), shared by all dimensions and all derivatives
            K = self.K[_NC * s : _NC * (s + 1)]
            weights = []
            for k in range(K.shape[1]):
                w = ca.DM(K[_DEG, k])
                for j in range(_DEG - 1, -1, -1):
                    w = w * tau + K[j, k]
                weights.append(w)
            out = ca.if_else(t < self.times[s + 1], (ca.horzcat(*weights) @ P).T, out)
        return ca.if_else(t < self.times[0], P[0, :].T, out)
