"""The plant: the full system in its original coordinates (p0, R, r, xi), integrated by RKMK4.

State vector ``x = (p0, vec(R), r, xi)`` of size ``18 + 2n``: base origin position in the world
(m), base attitude (column-major 3x3), joint coordinates and the twist ``xi = (omega0, v0, r_dot)``.
Input vector ``w = (u, tau_R, tau_r)`` of size ``4 + n``.

The step is the Runge-Kutta-Munthe-Kaas method of order 4: the attitude is advanced as
``R_n exp(theta)``, with ``theta`` integrated in the Lie algebra by ``theta' = dexp(-theta)^{-1} omega``,
so R stays on SO(3) to round-off. A run of many steps is one ``mapaccum`` loop.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cache, cached_property

import casadi as ca
import numpy as np

from aeromanip.errors import ArgumentError
from aeromanip.lie import so3
from aeromanip.model import Model
from aeromanip.model.description import ModelDescription
from aeromanip.model.rbd import inertial_parameters
from aeromanip.model.state import StateLayout
from aeromanip.model.variant import vary


def lift_wrench(u, tau_R):
    """Base wrench (torque, force; base frame, at the base origin) of lift u along base z and torque tau_R."""
    return ca.vertcat(tau_R, 0, 0, u)


def plant_rates(model: Model, x, wrench, tau_r, joint_losses: bool = False, bodies=None):
    """Rates of the plant state in local form: (dp0/dt, omega0, dr/dt, dxi/dt) under a base wrench
    (torque N m, force N; base frame, at the base origin; see :func:`lift_wrench`) and joint torques
    tau_r (N m or N).

    The attitude entry is the body angular velocity; :func:`rkmk4` turns it into ``dR/dt = R hat(omega)``.
    With ``joint_losses`` the description's viscous joint damping acts too (Coulomb friction is
    applied per step by :func:`joint_friction`). ``bodies``, if given, are the inertial parameters
    of the model's bodies (:attr:`Model.inertial_parameters`) in place of its own.
    """
    _, R, r, xi = StateLayout(model.n).split(x)
    if joint_losses and model.n:
        tau_r = tau_r - ca.DM([j.damping for j in model.joints]) * xi[6:]
    if bodies is None:
        xidot = model.f_forward_dynamics_wrench(R, r, xi, wrench, tau_r)
    else:
        xidot = model.f_forward_dynamics_params(R, r, xi, wrench, tau_r, bodies)
    return ca.vertcat(R @ xi[3:6], xi[0:3], xi[6:], xidot)


GUST_TIME = 1.0  # s, correlation time L/V of the Dryden-like gusts (a few metres of scale at a few m/s)
GUST_TERMS = 32  # sinusoids per axis


@dataclass(frozen=True)
class Gust:
    """Dryden-like turbulence: a gust velocity (m/s, world frame) of standard deviation ``intensity``
    per axis, as a deterministic function of time, and the force ``drag * velocity`` (N) it exerts.

    Each axis is a sum of :data:`GUST_TERMS` cosines ``a_k cos(w_k t + phi_k)`` whose amplitudes
    follow the first-order (Dryden longitudinal) spectrum ``Phi(w) = sigma^2 (2 T / pi) / (1 + (T w)^2)``,
    ``T = GUST_TIME``, sampled on log-spaced bands from 0.02/T to 50/T rad/s and scaled so that the
    variance is exactly ``sigma^2``; the frequencies within their bands and the phases are drawn from
    ``seed``. A function of time rather than a per-step noise input: the loop computes it at the
    integrator's own stage times, and runs of one plant share it.
    """

    intensity: float
    drag: float
    seed: int = 0

    @cached_property
    def terms(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(amplitudes, frequencies, phases), each 3 x GUST_TERMS (m/s, rad/s, rad)."""
        rng = np.random.default_rng(self.seed)
        edges = np.geomspace(0.02 / GUST_TIME, 50.0 / GUST_TIME, GUST_TERMS + 1)
        w = edges[:-1] * (edges[1:] / edges[:-1]) ** rng.uniform(size=(3, GUST_TERMS))
        power = (2 * GUST_TIME / np.pi) / (1 + (GUST_TIME * w) ** 2) * np.diff(edges)
        a = np.sqrt(2 * power / power.sum(axis=1, keepdims=True)) * self.intensity  # sum a^2 / 2 = sigma^2
        return a, w, rng.uniform(0, 2 * np.pi, size=(3, GUST_TERMS))

    def force(self, t):
        """The gust force at time ``t`` (N, world frame; SX or number)."""
        a, w, phi = (ca.DM(v) for v in self.terms)
        return self.drag * ca.sum2(a * ca.cos(w * t + phi))


def plant_parameters(description: ModelDescription, mass_scale=1.0, inertia_scale=1.0, com_shift=(), payloads=(),
                     wind=(0.0, 0.0, 0.0), turbulence: float = 0.0) -> np.ndarray:
    """The parameter vector of a parametric :class:`Plant` for the variant ``vary(description,
    mass_scale, inertia_scale, com_shift)`` (see :func:`aeromanip.model.variant.vary`), which picks
    up the point masses ``payloads`` ((link, kg) pairs, in the order of their times), with a
    constant ``wind`` force (N, world frame) and gusts of intensity ``turbulence`` (m/s).

    Layout: the inertial parameters of the variant's lumped bodies (10 per body,
    :func:`aeromanip.model.rbd.inertial_parameters`), the wind (3), the turbulence (1), then per
    payload the change of the bodies' parameters when it is picked up (10 per body). Computed from
    the same ``vary`` and lumping as the plant's own models, so the two cannot drift apart."""
    stages = [inertial_parameters(vary(description, mass_scale, inertia_scale, com_shift, payloads[:k]).tree)
              for k in range(len(payloads) + 1)]
    return np.concatenate([stages[0], np.asarray(wind, float), [float(turbulence)], *np.diff(stages, axis=0)])


@dataclass(frozen=True, eq=False)
class Plant:
    """The simulated vehicle where it differs from the controller's model.

    ``model``: the true vehicle; ``payloads``: ``(time, model)`` pairs, the model from that time on
    (payloads picked up; times increasing); ``wind``: constant force (N, world frame) and ``gust``
    (:class:`Gust`) on the base at its origin; ``noise``: standard deviations of the measurement
    noise per entry of the local state (see :func:`measure`), or None; ``seed`` draws it.

    ``parameters``, if given, makes the plant parametric: its bodies' inertial parameters, the wind
    force, the gusts' intensity and the payloads' changes of the bodies are then an input ``theta``
    of its functions, laid out as :func:`plant_parameters` gives them, and ``parameters`` is the
    plant's own ``theta``. ``model`` then gives the tree's kinematics and joint losses only, the
    payloads their times, and the gust (if any) its shape, scaled to the intensity in ``theta``.
    """

    model: Model
    payloads: tuple[tuple[float, Model], ...] = ()
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gust: Gust | None = None
    noise: np.ndarray | None = None
    seed: int = 0
    parameters: np.ndarray | None = None

    @property
    def nparameters(self) -> int:
        """The size of ``theta``: 0 for a plant that is not parametric."""
        return 0 if self.parameters is None else self.parameters.size

    def split(self, theta):
        """(bodies, wind, turbulence, [change of the bodies per payload]) of a parameter vector."""
        nb = self.model.inertial_parameters.size
        return (theta[:nb], theta[nb : nb + 3], theta[nb + 3],
                [theta[nb + 4 + k * nb : nb + 4 + (k + 1) * nb] for k in range(len(self.payloads))])

    def model_at(self, t, of, theta=None):
        """``of(model, bodies)`` for the model in effect at time ``t`` (an ``if_else`` chain over the
        payloads); ``bodies`` are its inertial parameters from ``theta`` when parametric, else None."""
        if self.parameters is not None:
            bodies, _, _, changes = self.split(theta)
            for (time, _), change in zip(self.payloads, changes):
                bodies = bodies + ca.if_else(t >= time, change, ca.DM.zeros(change.numel()))
            return of(self.model, bodies)
        value = of(self.model, None)
        for time, model in self.payloads:
            value = ca.if_else(t >= time, of(model, None), value)
        return value

    def force(self, t, theta=None):
        """External force on the base origin at time ``t`` (N, world frame)."""
        if self.parameters is not None:
            _, wind, intensity, _ = self.split(theta)
            return wind if self.gust is None else wind + intensity * replace(self.gust, intensity=1.0).force(t)
        f = ca.DM(self.wind)
        return f if self.gust is None else f + self.gust.force(t)

    def rates(self, t, x, wrench, tau_r, joint_losses: bool = False, theta=None):
        """:func:`plant_rates` of the true vehicle at time ``t`` under ``wrench`` plus the wind."""
        R = ca.reshape(x[3:12], 3, 3)
        total = wrench + ca.vertcat(ca.DM.zeros(3), R.T @ self.force(t, theta))  # the wind at the base origin, base frame
        return self.model_at(t, lambda m, bodies: plant_rates(m, x, total, tau_r, joint_losses, bodies), theta)

    def friction(self, t, x, dt: float, theta=None):
        """The state after the joints' Coulomb friction of the vehicle at time ``t`` acts for one
        step of ``dt`` s (:func:`joint_friction`)."""
        return self.model_at(t, lambda m, bodies: joint_friction(m, dt)(x) if bodies is None
                             else joint_friction(m, dt, parametric=True)(x, bodies), theta)

    def com(self, t, r, theta=None):
        """The true vehicle's CoM at time ``t`` and joints ``r`` (base frame, m)."""
        return self.model_at(t, lambda m, bodies: m.f_com(r) if bodies is None else m.f_com_params(r, bodies), theta)

    def noise_samples(self, count: int) -> np.ndarray:
        """``count`` measurement-noise vectors (rows), the same for every run of this plant."""
        return np.random.default_rng(self.seed).standard_normal((count, self.noise.size)) * self.noise


def measure(x, noise):
    """The state the sensors report: plant state ``x`` with ``noise`` added in local coordinates,
    ordered as the state: position (m, world), attitude (rotation vector, base frame: ``R exp(n)``),
    joints, angular rate (base frame), base-origin velocity (base frame), joint rates."""
    p0, R, r, xi = StateLayout((x.numel() - 18) // 2).split(x)
    n = r.numel()
    return StateLayout(n).join(p0 + noise[0:3], R @ so3.exp(noise[3:6]), r + noise[6 : 6 + n], xi + noise[6 + n :])


FRICTION_SWEEPS = 3  # Gauss-Seidel sweeps over the joints: exact for one joint, close for coupled ones


@cache
def joint_friction(model: Model, dt: float, parametric: bool = False) -> ca.Function:
    """CasADi function x -> the state after the description's Coulomb joint friction acts for one
    step of ``dt`` s; with ``parametric``, (x, bodies) -> that state for the model's tree with the
    bodies' inertial parameters ``bodies`` (:attr:`Model.inertial_parameters`).

    Friction is an impulse per joint bounded by ``friction * dt`` that opposes the joint rate and
    at most stops it (stick), found by projected Gauss-Seidel in the metric of M_s at the state, as
    a velocity-level time-stepping scheme does (MuJoCo's frictionloss, for one): a smooth sign
    function would need a stiffness that explicit integration of light joints cannot follow.
    """
    layout = StateLayout(model.n)
    x, bodies = ca.SX.sym("x", layout.size), ca.SX.sym("bodies", model.inertial_parameters.size if parametric else 0)
    frictional = [k for k, j in enumerate(model.joints) if j.friction > 0]
    p0, R, r, xi = layout.split(x)
    Ms = model.f_mass_matrix_params(r, bodies) if parametric else model.f_mass_matrix(r)
    cols = ca.solve(Ms, ca.DM.eye(model.nv)[:, [6 + k for k in frictional]]) if frictional else None
    total = [0.0] * len(frictional)  # accumulated impulse per joint, clamped as a whole
    for _ in range(FRICTION_SWEEPS):
        for c, k in enumerate(frictional):
            bound = model.joints[k].friction * dt
            new = ca.fmin(ca.fmax(total[c] - xi[6 + k] / cols[6 + k, c], -bound), bound)
            xi = xi + cols[:, c] * (new - total[c])
            total[c] = new
    args, names = ([x, bodies], ["x", "bodies"]) if parametric else ([x], ["x"])
    return ca.Function("joint_friction", args, [layout.join(p0, R, r, xi)], names, ["x_next"])


def rkmk4(x, t, dt: float, rates, k1=None):
    """One RKMK4 step of ``dt`` seconds from state x at time t.

    x is ``(p0, vec(R), rest)``; ``rates(t, x)`` returns ``(dp0/dt, omega, d rest/dt)`` with omega the
    body angular velocity (or ``rates`` is a triple of such functions, for the stages at t,
    t + dt/2 and t + dt). The attitude is advanced as ``R exp(theta)``, with theta integrated by
    ``dtheta/dt = dexp(-theta)^{-1} omega``. ``k1``, if given, is ``rates(t, x)`` already computed
    (at theta = 0 the local rate equals it).
    """
    p0, R0, rest = x[0:3], ca.reshape(x[3:12], 3, 3), x[12:]
    at = tuple(rates) if isinstance(rates, (tuple, list)) else (rates,) * 3

    def f(stage, tt, y):
        d = at[stage](tt, ca.vertcat(y[0:3], ca.vec(R0 @ so3.exp(y[3:6])), y[6:]))
        return ca.vertcat(d[0:3], so3.G_exp(y[3:6], d[3:6]), d[6:])

    y0 = ca.vertcat(p0, ca.DM.zeros(3), rest)
    k1 = f(0, t, y0) if k1 is None else k1
    k2 = f(1, t + dt / 2, y0 + dt / 2 * k1)
    k3 = f(1, t + dt / 2, y0 + dt / 2 * k2)
    k4 = f(2, t + dt, y0 + dt * k3)
    y = y0 + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.vertcat(y[0:3], ca.vec(R0 @ so3.exp(y[3:6])), y[6:])


@cache
def plant_step(model: Model, dt: float) -> ca.Function:
    """CasADi function (x, w) -> x after one RKMK4 step of ``dt`` seconds."""
    layout = StateLayout(model.n)
    x, w = ca.SX.sym("x", layout.size), ca.SX.sym("w", 4 + model.n)
    x_next = rkmk4(x, 0.0, dt, lambda t, xx: plant_rates(model, xx, lift_wrench(w[0], w[1:4]), w[4:]))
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
        raise ArgumentError(f"inputs must have {4 + model.n} columns (u, tau_R, tau_r), got {inputs.shape[1]}")
    from aeromanip.compiled import compile_function

    loop = compile_function(_plant_loop(model, float(dt), inputs.shape[0]))
    xs = np.array(loop(np.asarray(x0, float), inputs.T))
    return np.vstack([np.asarray(x0, float)[None, :], xs.T])
