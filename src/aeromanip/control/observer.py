"""Momentum-based observers of constant external disturbances (docs/ESTIMATION.md).

Each observer watches a momentum ``h`` whose model rate ``f(u, tau)`` is known and whose true rate
is ``f + d`` with ``d`` unknown: with the state ``q``, ``q' = f + d_hat`` and
``d_hat = K (h - q)``, the estimate obeys ``d_hat' = K (d - d_hat)``, so for constant ``d`` the
error decays as ``exp(-K t)``. Two momenta, in the CoM coordinates of §4.1:

* force: ``h = m p_dot`` (CoM momentum, world, N s), ``f = R e3 u + m a_g`` (29); ``d`` is the
  external force on the CoM (N, world);
* torque: ``h = M(r) xi = (mu, nu)`` (31), ``f`` = the right-hand side of (32) with the lift ``u``
  and the torques ``tau`` sent to the plant; ``d`` are the generalized torques on
  ``xi = (omega, r_dot)`` (N m; base torque in base coordinates, then one per joint).

Starting at ``q(0) = h(x(0))`` makes the estimates start at zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from aeromanip.control.core import E3
from aeromanip.control.gains import Gains
from aeromanip.dynamics import com
from aeromanip.model import Model
from aeromanip.model.names import joint_suffixes


@dataclass(frozen=True, eq=False)
class Observer:
    """The observers of ``estimate`` as expressions of the plant quantities they were built from.

    ``q``: observer states (symbol; force first, then torque; size 0 with no estimate); ``start``:
    ``q(0)`` for zero estimates; ``d_hat`` (3) and ``d_tau_hat`` (3 + n): the estimates, zeros
    when not estimated; ``estimates``: the estimated ones stacked as ``q``; ``names``: theirs.
    """

    q: ca.SX
    start: ca.SX
    d_hat: ca.SX
    d_tau_hat: ca.SX
    estimates: ca.SX
    names: list[str]
    model_rate: object  # (u, tau) -> f, the momenta's rates in the model

    def rate(self, u, tau):
        """``q'`` (N and N m) for lift ``u`` (N) and torques ``tau = (tau_R, tau_r)`` actually applied."""
        return self.model_rate(u, tau) + self.estimates


def momentum_observer(model: Model, gains: Gains, estimate, R, r, xi, pdot) -> Observer:
    """The observers of ``estimate`` (subset of ``("force", "torque")``) at base attitude ``R``,
    joints ``r``, ``xi = (omega, r_dot)`` and CoM velocity ``pdot`` (world, m/s)."""
    m, n = model.total_mass, model.n
    a_g = ca.DM([0.0, 0.0, -model.gravity])
    channels = []  # (name, momentum, model rate of (u, tau), gain, estimate names)
    if "force" in estimate:
        channels.append(("force", m * pdot, lambda u, tau: R @ E3 * u + m * a_g, gains.ko, [f"d_{a}" for a in "xyz"]))
    if "torque" in estimate:
        # M xi and (32)'s right-hand side by the O(n) Newton-Euler passes of the torque (53):
        # M xi = torque(r, 0, xi, 0); [mu x omega; 1/2 xi^T dM xi] - S^T e3 u = M_dot xi - torque(r, xi, 0, u)
        torque, zero = com.reduced_torque(model), ca.DM.zeros(3 + n)
        Mxi = torque(r, zero, xi, 0)
        rates = ca.jtimes(Mxi, r, xi[3:])
        channels.append(("torque", Mxi, lambda u, tau: rates - torque(r, xi, zero, u) + tau, gains.ki,
                         [f"dtau_{a}" for a in "xyz"] + [f"dtau{s}" for s in joint_suffixes(model.joint_names).values()]))
    h = ca.vertcat(ca.SX.zeros(0, 1), *[c[1] for c in channels])
    q = ca.SX.sym("obs", h.numel())
    k = ca.DM(np.concatenate([np.zeros(0)] + [c[3] for c in channels]))
    estimates = k * (h - q)
    parts, i = {}, 0
    for name, hc, *_ in channels:
        parts[name], i = estimates[i : i + hc.numel()], i + hc.numel()
    return Observer(
        q, h, parts.get("force", ca.DM.zeros(3)), parts.get("torque", ca.DM.zeros(3 + n)), estimates,
        [s for c in channels for s in c[4]], lambda u, tau: ca.vertcat(ca.SX.zeros(0, 1), *[c[2](u, tau) for c in channels]),
    )
