"""The closed loop: plant (original coordinates, RKMK4) with the controller and the dynamic extension.

Loop state ``X = (x, u, u_dot, [w], halted, ref)``: plant state, lift and its rate (controller
states of the dynamic extension), rotor speeds (thrusts for thrust-only rotors) when motors have a time constant, a flag set when
a monitored condition fails (from then on the state is frozen, so no NaN spreads, and the Python
layer reports the condition with its time and value), and the reference's waypoint values,
carried along unchanged.

By default the law is evaluated at every integrator stage (the continuous-time closed loop);
with ``control_dt`` its outputs and the lift the plant receives are held over each control period
(zero-order hold, as a flight controller's command to an external plant; the dynamic extension
still integrates ``u`` within the period). With actuators the commanded lift and base torque are
allocated to rotor thrusts once per period and the plant receives the full wrench the rotors
produce (torque and force, base frame, at the base origin; after a first-order motor lag if any),
lateral force included for tilted rotors.
The whole run is one CasADi ``mapaccum`` loop.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import casadi as ca
import numpy as np

from aeromanip.compiled import compile_function
from aeromanip.errors import SimulationError
from aeromanip.control import Controller
from aeromanip.lie import quat_from_rot
from aeromanip.rotors import Actuators
from aeromanip.sim.plant import StateLayout, joint_friction, lift_wrench, plant_rates, rkmk4


def record_names(controller: Controller, tip_frame: str | None, actuators: Actuators | None = None) -> list[str]:
    model = controller.model
    names = ["t", "com_x", "com_y", "com_z", "com_ref_x", "com_ref_y", "com_ref_z", "qw", "qx", "qy", "qz", "u"]
    names += ["tau_x", "tau_y", "tau_z", "V", "Vdot_design"]
    for j in model.joint_names:
        names += [f"r_{j}", f"r_ref_{j}", f"tau_{j}"]
    if tip_frame:
        names += ["tip_x", "tip_y", "tip_z"]
    if controller.reference.tip is not None:
        names += ["tip_ref_x", "tip_ref_y", "tip_ref_z"]
    if actuators is not None:
        names += actuators.names + ["saturated"]
    names += [f"margin_{c.name}" for c in controller.checks] + [f"value_{c.name}" for c in controller.checks]
    return names


def _record(controller: Controller, tip_frame, t, x, u, out, rotor, P):
    model = controller.model
    n = model.n
    p0, R, r, _ = StateLayout(n).split(x)
    uddot, tau, V, Vdot, com, com_ref, r_ref, margins, values = out[:9]
    joints = [ca.vertcat(r[i], r_ref[i], tau[3 + i]) for i in range(n)]
    parts = [t, com, com_ref, quat_from_rot(R), u, tau[:3], V, Vdot, *joints]
    if tip_frame:
        T = model.f_frame_pose(tip_frame)(r)
        parts.append(p0 + R @ T[:3, 3])
    ref = controller.reference
    if ref.tip is not None:
        tt = ca.SX.sym("t")
        parts.append(ca.Function("tip_ref", [tt, ref.symbol], [ref.tip_expr(tt)])(t, P))
    return ca.vertcat(*parts, *rotor, margins, values)


@cache
def loop_step(
    controller: Controller,
    dt: float,
    control_dt: float | None = None,
    tip_frame: str | None = None,
    actuators: Actuators | None = None,
    joint_losses: bool = False,
) -> ca.Function:
    """CasADi function (X, t) -> (X_next, record at t) for one control period.

    With ``joint_losses`` the plant applies the description's joint damping and Coulomb friction,
    which the law does not know.

    ``X = (x, u, u_dot, [w], halted, ref)``: the reference's waypoint values ride along unchanged,
    so one compiled loop serves any waypoints at the same times.

    With the law at every stage, the law and plant rates form one SX function (common
    subexpressions shared) called at the four stages of an MX step, so generated C holds the law
    once rather than four times.
    """
    model, law = controller.model, controller.law
    nx = StateLayout(model.n).size
    lag = actuators is not None and actuators.time_constant > 0
    nw = actuators.k if lag else 0
    nz = nx + 2 + nw  # integrated part of the loop state
    nref = controller.reference.symbol.numel()
    live = actuators is None and control_dt is None
    Sym = ca.MX if live else ca.SX
    X, t = Sym.sym("X", nz + 1 + nref), Sym.sym("t")
    z0, halted, P = X[:nz], X[nz], X[nz + 1 :]
    x, u = X[:nx], X[nx]

    def rates_with(uddot, tau, wrench=None, v_cmd=None):
        def rates(tt, z):
            dv = ca.DM.zeros(0, 1)
            if wrench is None:  # the law at every stage: the plant gets the integrated lift
                wrench_now = lift_wrench(z[nx], tau[:3])
            elif lag:
                v = z[nx + 2 :]
                wrench_now = actuators.layout.f_wrench(v)
                dv = (v_cmd - v) / actuators.time_constant
            else:
                wrench_now = wrench
            plant = plant_rates(model, z[:nx], wrench_now, tau[3:], joint_losses)
            return ca.vertcat(plant, z[nx + 1], uddot, dv)

        return rates

    rotor = []
    if live:
        tt, zz, PP = ca.SX.sym("t"), ca.SX.sym("z", nz), ca.SX.sym("ref", nref)
        o = law(tt, zz[:nx], zz[nx], zz[nx + 1], PP, ca.DM.zeros(0, 1))
        rates_fn = ca.Function("stage", [tt, zz, PP], [rates_with(o[0], o[1])(tt, zz), *o], {"cse": True})
        first = rates_fn(t, z0, P)
        out0 = first[1:]
        z = rkmk4(z0, t, dt, lambda t_, z_: rates_fn(t_, z_, P)[0], k1=first[0])
        if joint_losses:
            z = ca.vertcat(joint_friction(model, dt)(z[:nx]), z[nx:])
    else:
        out0 = law(t, x, u, X[nx + 1], P, ca.DM.zeros(0, 1))
        uddot, tau = out0[0], out0[1]
        # the lift held at its value at the start of the period, like the torques (and like a flight
        # controller's command to an external plant); u itself is integrated on
        wrench, v_cmd = lift_wrench(u, tau[:3]), None
        if actuators is not None:
            v_cmd, _, wrench, stage = actuators.layout.f_allocate(u, tau[:3])
            rotor = [X[nx + 2 : nx + 2 + nw] if lag else v_cmd, stage > 1]
        held = rates_with(uddot, tau, wrench, v_cmd)
        z = z0
        for k in range(int(round((control_dt or dt) / dt))):
            z = rkmk4(z, t + k * dt, dt, held)
            if joint_losses:
                z = ca.vertcat(joint_friction(model, dt)(z[:nx]), z[nx:])
    stop = ca.logic_or(halted > 0, ca.mmin(out0[7]) <= 0)
    X_next = ca.vertcat(ca.if_else(stop, z0, z), stop, P)
    rec = _record(controller, tip_frame, t, x, u, out0, rotor, P)
    opts = {} if live else {"cse": True}
    return ca.Function("loop_step", [X, t], [X_next, rec], ["X", "t"], ["X_next", "rec"], opts)


@dataclass
class Trajectory:
    """Samples of a closed-loop run: ``data[name]`` arrays over time, columns as in ``names``."""

    names: list[str]
    data: dict[str, np.ndarray]


def run(
    controller: Controller,
    x0,
    duration: float,
    dt: float,
    control_dt: float | None = None,
    tip_frame: str | None = None,
    actuators: Actuators | None = None,
    joint_losses: bool = False,
) -> Trajectory:
    """Simulate the closed loop from plant state x0 with hover lift ``u = m g``, ``u_dot = 0``.

    Rotors with a time constant start at the speeds (thrusts) of the hover allocation. Raises
    :class:`SimulationError` naming the time and condition if a monitored check fails.
    """
    model = controller.model
    period = control_dt or dt
    steps = int(round(duration / period))
    step = loop_step(controller, float(dt), None if control_dt is None else float(control_dt), tip_frame, actuators,
                     joint_losses)
    hover = model.total_mass * model.gravity
    X0 = [np.asarray(x0, float), [hover, 0.0]]
    if actuators is not None and actuators.time_constant > 0:
        X0.append(actuators.hover(hover))
    X0 = np.concatenate(X0 + [[0.0], controller.reference.values])
    ts = np.arange(steps) * period
    X_all, recs = compile_function(_loop(step, steps))(X0, ts.reshape(1, -1))
    X_end = np.array(X_all)[:, -1]
    last = np.array(step(X_end, steps * period)[1]).ravel()
    recs = np.hstack([np.array(recs), last[:, None]]).T
    names = record_names(controller, tip_frame, actuators)
    data = {k: recs[:, i] for i, k in enumerate(names)}
    _raise_on_failed_check(controller, data)
    return Trajectory(names, data)


@cache
def _loop(step: ca.Function, steps: int) -> ca.Function:
    return step.mapaccum("closed_loop", steps)


def _raise_on_failed_check(controller: Controller, data) -> None:
    first = None
    for c in controller.checks:
        bad = np.flatnonzero(~(data[f"margin_{c.name}"] > 0))
        if bad.size and (first is None or bad[0] < first[0]):
            first = (bad[0], c)
    if first is not None:
        k, c = first
        t, value = data["t"][k], data[f"value_{c.name}"][k]
        context = ""
        if "saturated" in data and np.any(data["saturated"][:k] > 0):
            sat = data["saturated"][:k] > 0
            context = (f" (the rotors could not produce the commanded lift and torque in {100 * sat.mean():.0f} % of the"
                       f" samples before, first at t = {data['t'][np.argmax(sat)]:.4f} s)")
        raise SimulationError.from_check(c, t, value, context)
