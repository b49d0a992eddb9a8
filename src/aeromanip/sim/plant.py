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


def plant_rates(model: Model, x, w):
    """Rates of the plant state in local form: (dp0/dt, omega0, dr/dt, dxi/dt) under inputs
    ``w = (u, tau_R, tau_r)`` (lift along base z at the base origin, N; torques, N m).

    The attitude entry is the body angular velocity; :func:`rkmk4` turns it into ``dR/dt = R hat(omega)``.
    """
    return _rates(model, x, lambda R, r, xi: model.f_forward_dynamics(R, r, xi, w[0], w[1:]))


def plant_rates_wrench(model: Model, x, wrench, tau_r):
    """Rates of the plant state as :func:`plant_rates`, under any base wrench (torque N m, force N;
    base frame, at the base origin) and joint torques tau_r (N m or N)."""
    return _rates(model, x, lambda R, r, xi: model.f_forward_dynamics_wrench(R, r, xi, wrench, tau_r))


def _rates(model: Model, x, xidot):
    _, R, r, xi = StateLayout(model.n).split(x)
    return ca.vertcat(R @ xi[3:6], xi[0:3], xi[6:], xidot(R, r, xi))


def rkmk4(x, t, dt: float, rates, k1=None):
    """One RKMK4 step of ``dt`` seconds from state x at time t.

    x is ``(p0, vec(R), rest)``; ``rates(t, x)`` returns ``(dp0/dt, omega, d rest/dt)`` with omega the
    body angular velocity. The attitude is advanced as ``R exp(theta)``, with theta integrated by
    ``dtheta/dt = dexp(-theta)^{-1} omega``. ``k1``, if given, is ``rates(t, x)`` already computed
    (at theta = 0 the local rate equals it).
    """
    p0, R0, rest = x[0:3], ca.reshape(x[3:12], 3, 3), x[12:]

    def f(tt, y):
        d = rates(tt, ca.vertcat(y[0:3], ca.vec(R0 @ so3.exp(y[3:6])), y[6:]))
        return ca.vertcat(d[0:3], so3.G_exp(y[3:6]) @ d[3:6], d[6:])

    y0 = ca.vertcat(p0, ca.DM.zeros(3), rest)
    k1 = f(t, y0) if k1 is None else k1
    k2 = f(t + dt / 2, y0 + dt / 2 * k1)
    k3 = f(t + dt / 2, y0 + dt / 2 * k2)
    k4 = f(t + dt, y0 + dt * k3)
    y = y0 + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.vertcat(y[0:3], ca.vec(R0 @ so3.exp(y[3:6])), y[6:])


@cache
def plant_step(model: Model, dt: float) -> ca.Function:
    """CasADi function (x, w) -> x after one RKMK4 step of ``dt`` seconds."""
    layout = StateLayout(model.n)
    x, w = ca.SX.sym("x", layout.size), ca.SX.sym("w", 4 + model.n)
    x_next = rkmk4(x, 0.0, dt, lambda t, xx: plant_rates(model, xx, w))
    return ca.Function("plant_step", [x, w], [x_next], ["x", "w"], ["x_next"])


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
    from aeromanip.compiled import compile_function

    loop = compile_function(_plant_loop(model, float(dt), inputs.shape[0]))
    xs = np.array(loop(np.asarray(x0, float), inputs.T))
    return np.vstack([np.asarray(x0, float)[None, :], xs.T])
