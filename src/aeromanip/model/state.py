"""The plant state vector of a model with n joints and its layout (used by every layer above the model).

``x = (p0, vec(R), r, xi)`` of size ``18 + 2n``: base origin position in the world (m), base
attitude (column-major 3x3, base to world), joint coordinates and the twist
``xi = (omega0, v0, r_dot)`` (angular velocity and velocity of the base origin, base frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class StateLayout:
    """Index ranges of the plant state vector for a model with n joints."""

    n: int

    @property
    def size(self) -> int:
        return 18 + 2 * self.n

    def split(self, x):
        """Return (p0, R, r, xi) views of a state vector (CasADi or numpy)."""
        n = self.n
        p0, Rv, r, xi = x[0:3], x[3:12], x[12 : 12 + n], x[12 + n : 18 + 2 * n]
        R = ca.reshape(Rv, 3, 3) if isinstance(x, (ca.SX, ca.MX, ca.DM)) else np.reshape(Rv, (3, 3), order="F")
        return p0, R, r, xi

    def join(self, p0, R, r, xi):
        if isinstance(R, (ca.SX, ca.MX, ca.DM)):
            return ca.vertcat(p0, ca.vec(R), r, xi)
        return np.concatenate([np.ravel(p0), np.ravel(R, order="F"), np.ravel(r), np.ravel(xi)])
