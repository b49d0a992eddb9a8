"""Simultaneous CoM and tip tracking for a planar two-link arm (paper §5, (57)-(61), docs/ERRATA.md §9-10).

The arm's joints turn about the base y axis; the tip relative to the *system* CoM is then a
two-link chain in the base x-z plane, ``t(r) - c(r) = -L1 (s1, 0, c1) - L2 (s12, 0, c12)`` with
effective lengths L1, L2 (for rods with joint 1 at the base CoM,
``L1 = l1 (1 - (m1/2 + m2)/m)``, ``L2 = l2 (1 - m2/(2m))``). Given the desired thrust direction
c3 = b_d/|b_d| (58) and ``w = y_d - x_d``, ``c2 = s c3 x w/|c3 x w|`` (59), ``R_d = [c2 x c3, c2, c3]``
(60), and (61) ``R_d^T w = t(r_d) - c(r_d)`` is solved in closed form, elbow sign ``e``. The four
solutions are the choices of ``s`` and ``e``. R_d and r_d depend on the state through b_d, so their
derivatives are total time derivatives along the flow (docs/ERRATA.md §10), taken by AD.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from aeromanip.control.core import Check
from aeromanip.errors import Error
from aeromanip.model import Model

MIN_ARM_PLANE_SINE = 0.02  # |c3 x w|/|w|: the tip must not lie on the thrust axis through the CoM
# How far (relative to L1 + L2) t(r) - c(r) may be from the two-link form for the closed form to be
# used: angles printed to four decimals (rpy = 1.5708, up to 5e-5 rad from k pi/2) pass, read as
# written; the closed form's tip then misses its target by at most this much.
PLANAR_TOL = 1e-4


class TipError(Error, ValueError):
    """Tip tracking is impossible: unsuitable model or a target out of reach."""


@dataclass(frozen=True)
class PlanarTwoLinkIK:
    """Effective two-link geometry of a model's arm about the system CoM (docs/ERRATA.md §9)."""

    L1: float
    L2: float

    @classmethod
    def from_model(cls, model: Model, tip_frame: str) -> "PlanarTwoLinkIK":
        """Identify L1, L2 from the model and check that t(r) - c(r) has the two-link form, to
        ``PLANAR_TOL`` (the model is used as read; nothing is rounded)."""
        if model.n != 2:
            raise TipError(f"tip tracking needs a planar two-link arm; the model has {model.n} joints")

        def rel(r):
            return model.frame_pose(tip_frame, r)[:3, 3] - model.com(r)

        L1 = -rel([np.pi / 2, -np.pi / 2])[0]
        L2 = -rel([np.pi / 2, -np.pi / 2])[2]
        ik = cls(float(L1), float(L2))
        rng = np.random.default_rng(0)
        for r in rng.uniform(-np.pi, np.pi, (20, 2)):
            if np.abs(rel(r) - ik.chain(r)).max() > PLANAR_TOL * (ik.L1 + ik.L2):
                raise TipError(
                    "tip tracking needs an arm whose two joints turn about the base y axis through the base CoM "
                    f"(as in the hexrotor-arm preset); frame '{tip_frame}' does not move that way"
                )
        return ik

    def chain(self, r) -> np.ndarray:
        """t(r) - c(r) in the base frame, m."""
        s1, c1, s12, c12 = np.sin(r[0]), np.cos(r[0]), np.sin(r[0] + r[1]), np.cos(r[0] + r[1])
        return np.array([-self.L1 * s1 - self.L2 * s12, 0.0, -self.L1 * c1 - self.L2 * c12])

    @property
    def reach(self) -> tuple[float, float]:
        """Smallest and largest distance of the tip from the system CoM, m (with a 0.1 % margin)."""
        return abs(self.L1 - self.L2) * 1.001 + 1e-9, (self.L1 + self.L2) * 0.999

    def joints(self, d, elbow):
        """r with ``t(r) - c(r) = d`` (base frame, d[1] = 0) for elbow sign ``elbow`` (CasADi)."""
        X, Z = -d[0], -d[2]
        cos2 = (X**2 + Z**2 - self.L1**2 - self.L2**2) / (2 * self.L1 * self.L2)
        r2 = elbow * ca.acos(ca.fmin(ca.fmax(cos2, -1), 1))
        r1 = ca.atan2(X, Z) - ca.atan2(self.L2 * ca.sin(r2), self.L1 + self.L2 * ca.cos(r2))
        return ca.vertcat(r1, r2)

    def solve(self, b_d, w, c2_sign, elbow):
        """(R_d, r_d, |c3 x w|/|w|) of (58)-(61) for thrust b_d and tip offset w = y_d - x_d."""
        c3 = b_d / ca.norm_2(b_d)
        n = ca.cross(c3, w)
        sine = ca.norm_2(n) / ca.norm_2(w)
        c2 = c2_sign * n / ca.norm_2(n)
        R_d = ca.horzcat(ca.cross(c2, c3), c2, c3)
        return R_d, self.joints(R_d.T @ w, elbow), sine

    def check_reach(self, times, distances) -> None:
        """Raise :class:`TipError` at the first time the tip target leaves the reachable shell."""
        lo, hi = self.reach
        bad = np.flatnonzero((distances > hi) | (distances < lo))
        if bad.size:
            k = bad[0]
            side = f"beyond the arm's reach {hi:.4f} m" if distances[k] > hi else f"closer than the arm's minimum {lo:.4f} m"
            raise TipError(f"t = {times[k]:.4f} s: the tip target is {distances[k]:.4f} m from the CoM target, {side}")


def tip_targets(ik: PlanarTwoLinkIK, reference, c2_sign: float, elbow: float):
    """``targets(t, b_d, flow)`` for the controllers: IK attitude and joints, plus their check."""

    def targets(t, b_d, flow):
        w = reference.tip_expr(t) - reference.com_expr(t)
        R_d, r_d, sine = ik.solve(b_d, w, c2_sign, elbow)
        lo, hi = ik.reach
        dist = ca.norm_2(w)
        checks = [
            (Check("arm_plane", "the tip target lies on the thrust axis (|c3 x w|/|w| = {value:.2e}): (59) is undefined"),
             sine - MIN_ARM_PLANE_SINE, sine),
            (Check("reach", f"the tip target is {{value:.4f}} m from the CoM target, outside the arm's reach [{lo:.4f}, {hi:.4f}] m"),
             ca.fmin(hi - dist, dist - lo), dist),
        ]
        return R_d, r_d, checks

    return targets
