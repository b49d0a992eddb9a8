"""A constant reference: one value at all times, with derivatives that are exact zeros."""

from __future__ import annotations

import casadi as ca
import numpy as np

from aeromanip.errors import ArgumentError


class Hold:
    """The reference ``value`` (d,) at every time.

    Its value is a parameter like a spline's waypoints (``points``, 1 x d: a compiled loop serves
    any held value), and its time derivatives are zeros by construction (:attr:`constant`), so a
    law built on the reference's jet folds every term they multiply away rather than computing
    it with derivatives that come out as round-off.
    """

    constant = True
    times = np.zeros(0)  # no segment: it holds everywhere

    def __init__(self, value, name: str = "reference"):
        value = np.atleast_1d(np.asarray(value, float)).ravel()
        if not np.all(np.isfinite(value)):
            raise ArgumentError(f"{name}: a held value must be finite")
        self.points, self.name = value[None, :], name

    def expr(self, t, points=None):
        """The value (column vector) at any time t; ``points`` (1 x d) default to the given."""
        P = ca.DM(self.points) if points is None else points
        if P.shape != self.points.shape:
            raise ArgumentError(f"{self.name}: points must be {self.points.shape}, got {P.shape}")
        return P[0, :].T
