"""A sampled trajectory (times and values, e.g. from a planner) as a smooth CasADi function of t."""

from __future__ import annotations

import casadi as ca
import numpy as np

from aeromanip.errors import ArgumentError

DEGREE = 7  # C^6: the CoM law differentiates p_d four times, and AD along the flow needs two more


class Sampled:
    """Interpolating B-spline of degree 7 through ``values`` (m x d) at increasing ``times`` (m,).

    Each column passes through its samples and is C^6, so the laws' derivatives up to p_d^(4) and
    beyond are continuous; before the first and after the last sample it holds the end values
    (give samples that start and end at rest for a smooth start and stop). It is CasADi's bspline
    interpolant: one call node in the expression graph whatever the number of samples, with
    derivatives and generated C. The samples are constants of the expression (``points`` is empty,
    so nothing of it is a run-time input of a compiled loop, unlike :class:`MinSnap` waypoints).
    """

    def __init__(self, times, values, name: str = "reference"):
        times = np.asarray(times, float).ravel()
        values = np.asarray(values, float)
        if values.ndim == 1:
            values = values[:, None]
        if len(times) < DEGREE + 1:
            raise ArgumentError(f"{name}: a sampled trajectory needs at least {DEGREE + 1} samples, got {len(times)}")
        if values.shape[0] != len(times):
            raise ArgumentError(f"{name}: {len(times)} times but {values.shape[0]} samples")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
            raise ArgumentError(f"{name}: times and samples must be finite")
        bad = np.flatnonzero(np.diff(times) <= 0)
        if bad.size:
            k = int(bad[0])
            raise ArgumentError(f"{name}: times must increase (times[{k}] = {times[k]} >= times[{k + 1}] = {times[k + 1]})")
        self.times, self.values, self.name = times, values, name
        self.points = np.zeros((0, values.shape[1]))
        self._spline = ca.interpolant(f"sampled_{name}", "bspline", [times], values.ravel(order="C"), {"degree": [DEGREE]})

    def expr(self, t, points=None):
        """Value at time t (CasADi scalar) as a column vector (``points`` is accepted and unused)."""
        return self._spline(ca.fmin(ca.fmax(t, self.times[0]), self.times[-1]))
