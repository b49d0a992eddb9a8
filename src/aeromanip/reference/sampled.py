"""A sampled trajectory (times and values, e.g. from a planner) as a smooth CasADi function of t."""

from __future__ import annotations

import casadi as ca
import numpy as np

from aeromanip.errors import ArgumentError

DEGREE = 7  # C^6: the CoM law differentiates p_d four times, and AD along the flow needs two more
#: s: samples closer than this are thinned to it. The spline's k-th derivative amplifies the
#: samples' round-off (and printed digits) by ~ h^-k, and the laws use k = 6: at 0.2 ms a smooth
#: move's full-precision samples already gave a run 5 m off, at 10 ms the derivatives stay clean.
MIN_SPACING = 0.01
#: a thinned-out sample may differ from the spline through the kept ones by this much, relative
#: to max(1, the column's largest magnitude); more means detail finer than MIN_SPACING (or noise)
THIN_TOL = 1e-5


class Sampled:
    """Interpolating B-spline of degree 7 through ``values`` (m x d) at increasing ``times`` (m,).

    Each column passes through its samples and is C^6, so the laws' derivatives up to p_d^(4) and
    beyond are continuous; before the first and after the last sample it holds the end values
    (give samples that start and end at rest for a smooth start and stop). It is CasADi's bspline
    interpolant: one call node in the expression graph whatever the number of samples, with
    derivatives and generated C. The samples are constants of the expression (``points`` is empty,
    so nothing of it is a run-time input of a compiled loop, unlike :class:`MinSnap` waypoints).

    Samples closer than :data:`MIN_SPACING` are thinned to it (greedily from the first; the last
    is kept) and the spline passes through the kept ones; every sample left out must lie on it
    within :data:`THIN_TOL`, else :class:`ArgumentError` says so. ``kept`` are the indices used.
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
        self.kept = _thinned(times)
        self.times, self.values, self.name = times[self.kept], values[self.kept], name
        self.points = np.zeros((0, values.shape[1]))
        self._spline = ca.interpolant(f"sampled_{name}", "bspline", [self.times], self.values.ravel(order="C"),
                                      {"degree": [DEGREE]})
        if self.kept.size < times.size:
            self._check_thinned(times, values)

    def _check_thinned(self, times: np.ndarray, values: np.ndarray) -> None:
        """Every sample left out lies on the spline within THIN_TOL, else ArgumentError naming it."""
        spline = np.array(self._spline.map(times.size)(times.reshape(1, -1))).reshape(values.shape[1], -1).T
        miss = np.abs(spline - values) / np.maximum(1.0, np.abs(values).max(axis=0))
        k, j = np.unravel_index(np.argmax(miss), miss.shape)
        if miss[k, j] > THIN_TOL:
            step = float(np.median(np.diff(times)))
            raise ArgumentError(
                f"{self.name}: the samples are {step:.3g} s apart; the C^6 spline needs them at least {MIN_SPACING:g} s "
                f"apart (closer ones amplify their round-off in the derivatives the law uses), and the spline through "
                f"every {MIN_SPACING:g} s of them misses sample {k} (t = {times[k]:g} s, column {j}) by "
                f"{abs(spline[k, j] - values[k, j]):.3g}: the samples have detail (or noise) finer than "
                f"{MIN_SPACING:g} s; give samples {MIN_SPACING:g} s apart or more of a smooth path")

    def expr(self, t, points=None):
        """Value at time t (CasADi scalar) as a column vector (``points`` is accepted and unused)."""
        return self._spline(ca.fmin(ca.fmax(t, self.times[0]), self.times[-1]))


def _thinned(times: np.ndarray) -> np.ndarray:
    """Indices of the samples kept: greedily from the first, each at least MIN_SPACING (to
    round-off) after the previous, the last always (replacing the one before it when closer than
    half the spacing); at least DEGREE + 1 of them, more closely spaced for a short span."""
    spacing = min(MIN_SPACING, (times[-1] - times[0]) / DEGREE) * (1 - 1e-6)
    keep, last = [0], times[0]
    for i in range(1, times.size):
        if times[i] - last >= spacing:
            keep.append(i)
            last = times[i]
    if keep[-1] != times.size - 1:
        if times[-1] - times[keep[-1]] < spacing / 2 and len(keep) > DEGREE + 1:
            keep[-1] = times.size - 1
        else:
            keep.append(times.size - 1)
    return np.array(keep)
