"""The plant: the full system in its original coordinates (p0, R, r, xi), integrated by RKMK4.

State vector ``x = (p0, vec(R), r, xi)`` of size ``18 + 2n``: base origin position in the world
(m), base attitude (column-major 3x3), joint coordinates and the twist ``xi = (omega0, v0, r_dot)``.
Input vector ``w = (u, tau_R, tau_r)`` of size ``4 + n``.

The step is the Runge-Kutta-Munthe-Kaas method of order 4: the attitude is advanced as
``R_n exp(theta)``, with ``theta`` integrated in the Lie algebra by ``theta' = dexp(-theta)^{-1} omega``,
so R stays on SO(3) to round-off. A run of many steps is one ``mapaccum`` loop.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import casadi as ca
import numpy as np

from aeromanip.lie import so3
from aeromanip.model import Model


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


def _local_rates(model: Model, R0, x_loc, w):
    """Rates of the local state (p0, theta, r, xi) with R = R0 exp(theta)."""
    n = model.n
    p0, th, r, xi = x_loc[0:3], x_loc[3:6], x_loc[6 : 6 + n], x_loc[6 + n :]
    R = R0 @ so3.exp(th)
    omega, v0 = xi[0:3], xi[3:6]
    xidot = model.f_forward_dynamics(R, r, xi, w[0], w[1:])
    return ca.vertcat(R @ v0, so3.G_exp(th) @ omega, xi[6:], xidot)


def rkmk4(model: Model, x, w, dt: float, rates=None):
    """One RKMK4 step of the plant from state x under input w held over ``dt`` (s).

    ``rates(R0, x_loc, w)`` gives the local-state rates; the default is the free plant.
    """
    layout = StateLayout(model.n)
    rates = rates or (lambda R0, xl, ww: _local_rates(model, R0, xl, ww))
    p0, R0, r, xi = layout.split(x)
    y0 = ca.vertcat(p0, ca.SX.zeros(3), r, xi)
    k1 = rates(R0, y0, w)
    k2 = rates(R0, y0 + dt / 2 * k1, w)
    k3 = rates(R0, y0 + dt / 2 * k2, w)
    k4 = rates(R0, y0 + dt * k3, w)
    y = y0 + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    n = model.n
    return layout.join(y[0:3], R0 @ so3.exp(y[3:6]), y[6 : 6 + n], y[6 + n :])


@cache
def plant_step(model: Model, dt: float) -> ca.Function:
    """CasADi function (x, w) -> x after one RKMK4 step of ``dt`` seconds."""
    layout = StateLayout(model.n)
    x, w = ca.SX.sym("x", layout.size), ca.SX.sym("w", 4 + model.n)
    return ca.Function("plant_step", [x, w], [rkmk4(model, x, w, dt)], ["x", "w"], ["x_next"])


@cache
def _plant_loop(model: Model, dt: float, steps: int) -> ca.Function:
    return plant_step(model, dt).mapaccum("plant_loop", steps)


def simulate_plant(model: Model, x0, inputs, dt: float) -> np.ndarray:
    """Integrate the plant from x0 under per-step inputs (array steps x (4+n)).

    Returns the states at t = 0, dt, ..., steps*dt as an array (steps+1) x (18+2n).
    """
    inputs = np.atleast_2d(np.asarray(inputs, float))
    if inputs.shape[1] != 4 + model.n:
        raise ValueError(f"inputs must have {4 + model.n} columns (u, tau_R, tau_r), got {inputs.shape[1]}")
    loop = _plant_loop(model, float(dt), inputs.shape[0])
    xs = np.array(loop(np.asarray(x0, float), inputs.T))
    return np.vstack([np.asarray(x0, float)[None, :], xs.T])
