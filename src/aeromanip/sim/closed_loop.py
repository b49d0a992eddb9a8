"""The closed loop: plant (original coordinates, RKMK4) with the controller and its own states.

Loop state ``X = (x, u, u_dot, [v], [obs], halted, ref, [theta])``: plant state, lift and its rate
(the dynamic extension), the rotor variables when motors have a time constant (speeds, or thrusts
for rotors known only by thrust), the observer states when the law estimates disturbances, a flag
set when a monitored condition fails (from then on the state is frozen, so no NaN spreads, and the
Python layer reports the condition with its time and value), the reference's waypoint values and,
with a parametric plant, its parameters (bodies, wind, turbulence, payloads; see
:func:`aeromanip.sim.plant.plant_parameters`), both carried along unchanged: runs with other
waypoints or another variant of the plant reuse the compiled loop.

By default the law is evaluated at every integrator stage (the continuous-time closed loop, the
observers integrated with the plant). With ``control_dt`` its outputs and the lift the plant
receives are held over each control period (zero-order hold, as a flight controller's command to
an external plant: the dynamic extension still integrates ``u`` within the period, the observers
take one step per period with the inputs actually applied, exactly as
:class:`aeromanip.FlightController` does). With actuators the commanded lift and base torque are
allocated to rotor thrusts once per period and the plant receives the full wrench the rotors
produce (torque and force, base frame, at the base origin; after a first-order motor lag if any),
lateral force included for tilted rotors.

With a :class:`aeromanip.sim.plant.Plant` the plant is the true vehicle (its own model, switched
at each payload's time, and the wind at the base origin) and the law sees the state with the
sensors' noise added, one sample per step (a per-step input of the step).

A :class:`ClosedLoop` is built once: its step is one CasADi function, compiled as a ``mapaccum``
over a fixed number of steps (:data:`CHUNK`) and called as often as a run needs, so building and
compiling cost the same for any duration, and later runs with other initial states or waypoint
values reuse everything.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import casadi as ca
import numpy as np

import aeromanip.compiled as compiled
from aeromanip.control import Controller
from aeromanip.errors import ArgumentError, ResourceError, SimulationError, numbers
from aeromanip.lie import quat_from_rot
from aeromanip.rotors import Actuators
from aeromanip.sim.plant import Plant, StateLayout, joint_friction, lift_wrench, measure, plant_rates, rkmk4

CHUNK = 500  # records per call of the compiled loop


def available_memory() -> int | None:
    """Memory (bytes) the system can give a process now without swapping (Linux MemAvailable,
    else the free physical pages), or None where neither is known."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


@dataclass(frozen=True)
class Channel:
    """A recorded quantity: column name and unit."""

    name: str
    unit: str


@dataclass
class Trajectory:
    """Samples of a closed-loop run: ``data[name]`` arrays over time, columns as in ``names``."""

    names: list[str]
    data: dict[str, np.ndarray]


def _channels(controller: Controller, tip_frame, t, x, u, out, rotor, P, plant: Plant | None = None, theta=None,
              tool_axis=None):
    """(Channel, expression) pairs of everything a run records, in column order, at the plant
    state ``x`` (the law's outputs ``out`` may come from a measured one): ``com_*`` is the
    controller's model's CoM there, what the law tracks; ``true_com_*`` the plant's own, when its
    bodies differ or may (a parametric plant of parameters ``theta``); with a tip axis reference
    and ``tool_axis`` (tip frame), the tool's axis ``tip_axis_*`` (world), its reference
    ``tip_axis_ref_*`` and the angle ``tip_axis_error`` (rad) between them."""
    model = controller.model
    p0, R, r, xi = StateLayout(model.n).split(x)
    o = dict(zip(controller.law.name_out(), out))
    R_ref = ca.reshape(o["attitude_ref"], 3, 3)
    rows = [(Channel("t", "s"), t)]

    def vector(prefix, unit, value, axes="xyz"):
        rows.extend((Channel(f"{prefix}{a}", unit), value[i]) for i, a in enumerate(axes))

    vector("com_", "m", p0 + R @ model.f_com(r))
    vector("com_ref_", "m", o["com_ref"])
    if plant is not None and (plant.model is not model or plant.payloads or plant.parameters is not None):
        vector("true_com_", "m", p0 + R @ plant.com(t, r, theta))
    vector("p0_", "m", p0)
    vector("q", "-", quat_from_rot(R), "wxyz")
    vector("q_ref_", "-", quat_from_rot(R_ref), "wxyz")
    vector("v_", "m/s", R @ xi[3:6])
    vector("omega_", "rad/s", xi[0:3])
    rows.append((Channel("u", "N"), u))
    vector("tau_", "N m", o["tau"])
    rows += [(Channel("V", "-"), o["V"]), (Channel("Vdot_design", "1/s"), o["Vdot_design"])]
    for i, j in enumerate(model.joints):
        unit, force = ("m", "N") if j.type == "prismatic" else ("rad", "N m")
        rows += [(Channel(f"r_{j.name}", unit), r[i]), (Channel(f"r_ref_{j.name}", unit), o["joints_ref"][i]),
                 (Channel(f"rdot_{j.name}", f"{unit}/s"), xi[6 + i]), (Channel(f"tau_{j.name}", force), o["tau"][3 + i])]
    if tip_frame:
        vector("tip_", "m", p0 + R @ model.f_frame_pose(tip_frame)(r)[:3, 3])
    ref = controller.reference
    if ref.tip is not None:
        tt = ca.SX.sym("t")
        vector("tip_ref_", "m", ca.Function("tip_ref", [tt, ref.symbol], [ref.tip_expr(tt)])(t, P))
    if tip_frame and tool_axis is not None and ref.tip_axis is not None:
        axis = R @ model.f_frame_pose(tip_frame)(r)[:3, :3] @ ca.DM(tool_axis)
        d = ca.Function("tip_axis_ref", [tt, ref.symbol], [ref.tip_axis_expr(tt)])(t, P)
        d = d / ca.norm_2(d)
        vector("tip_axis_", "-", axis)
        vector("tip_axis_ref_", "-", d)
        rows.append((Channel("tip_axis_error", "rad"), ca.atan2(ca.norm_2(ca.cross(axis, d)), ca.dot(axis, d))))
    for name, value in zip(controller.estimate_names, ca.vertsplit(o["estimates"])):
        rows.append((Channel(name, "N" if name.startswith("d_") else "N m"), value))
    if rotor:
        names = rotor[0]
        unit = "rad/s" if names[0].startswith("w") else "N"
        rows += [(Channel(n, unit), v) for n, v in zip(names, ca.vertsplit(rotor[1]))]
        rows.append((Channel("saturated", "-"), rotor[2]))
    for c, m, v in zip(controller.checks, ca.vertsplit(o["margins"]), ca.vertsplit(o["values"])):
        rows += [(Channel(f"margin_{c.name}", "-"), m), (Channel(f"value_{c.name}", "-"), v)]
    return rows


class ClosedLoop:
    """The closed loop of ``controller`` and the plant, built once and run many times.

    ``dt`` (s) is the integration step; ``control_dt`` (a whole multiple of dt) holds the law's
    outputs; ``tip_frame`` adds the tool tip to the record; ``actuators`` put rotors between law
    and plant; ``joint_losses`` makes the plant apply the description's joint damping and Coulomb
    friction, which the law does not know; ``plant`` (:class:`aeromanip.sim.plant.Plant`) is the
    true vehicle with its wind and the sensors' noise, when they differ from the controller's
    model (noise samples are then a per-step input of the step, drawn by :meth:`Plant.noise_samples`;
    a parametric plant's parameters are part of the loop state, see :meth:`loop_state`).
    ``record_dt`` (a whole multiple of the control period, default the period) is the interval of
    the recorded samples (noise needs a record every period). With a tip axis reference,
    ``tool_axis`` (a unit vector in the tip frame) records the tool's axis and its error.
    ``channels`` lists what a run records; ``record(X, t[, noise])`` computes them at a loop state.
    """

    def __init__(self, controller: Controller, dt: float, control_dt: float | None = None, tip_frame: str | None = None,
                 actuators: Actuators | None = None, joint_losses: bool = False, plant: Plant | None = None,
                 record_dt: float | None = None, tool_axis=None):
        self.controller, self.dt, self.control_dt = controller, float(dt), None if control_dt is None else float(control_dt)
        self.tip_frame, self.actuators, self.joint_losses, self.plant = tip_frame, actuators, joint_losses, plant
        self.tool_axis = None if tool_axis is None else np.asarray(tool_axis, float) / np.linalg.norm(tool_axis)
        self.nnoise = plant.noise.size if plant is not None and plant.noise is not None else 0
        self.period = self.control_dt or self.dt
        self.record_every = 1 if record_dt is None else int(round(record_dt / self.period))
        self.record_dt = self.record_every * self.period
        if record_dt is not None and (self.record_every < 1 or abs(self.record_dt - record_dt) > 1e-9 * record_dt):
            raise ArgumentError(f"record_dt = {record_dt} s must be a whole multiple of the control period {self.period} s")
        if self.record_every > 1 and self.nnoise:
            raise ArgumentError("record_dt: sensor noise is sampled every control period; record every period with noise")
        model = controller.model
        self.nx = StateLayout(model.n).size
        self.nv = actuators.k if actuators is not None and actuators.time_constant > 0 else 0
        self.nobs = controller.law.nnz_in(5)
        self.nref = controller.reference.symbol.numel()
        self.nplant = plant.nparameters if plant is not None else 0
        self.step, self.record, self.channels = self._build()
        self.names = [c.name for c in self.channels]
        self._compiled: dict[tuple, ca.Function] = {}  # by compile settings
        self._maps: dict[tuple, ca.Function] = {}

    # --- the step --------------------------------------------------------------------------------

    def _build(self):
        controller, model, law = self.controller, self.controller.model, self.controller.law
        nx, nv, nobs, nref, nplant, dt = self.nx, self.nv, self.nobs, self.nref, self.nplant, self.dt
        actuators, losses = self.actuators, self.joint_losses
        lag = nv > 0
        nz = nx + 2 + nv
        live = actuators is None and self.control_dt is None
        X, t = ca.SX.sym("X", nz + nobs + 1 + nref + nplant), ca.SX.sym("t")
        z0, obs, halted = X[:nz], X[nz : nz + nobs], X[nz + nobs]
        P, theta = X[nz + nobs + 1 : nz + nobs + 1 + nref], X[nz + nobs + 1 + nref :]
        x, u, udot = X[:nx], X[nx], X[nx + 1]
        plant, noise = self.plant, ca.SX.sym("noise", self.nnoise)
        noisy = self.nnoise > 0

        def sensed(xx, nn):
            return measure(xx, nn) if noisy else xx

        def true_rates(tt, xx, wrench, tau_r, th):
            if plant is None:
                return plant_rates(model, xx, wrench, tau_r, losses)
            return plant.rates(tt, xx, wrench, tau_r, losses, th)

        def rates_with(uddot, tau, th, wrench=None, v_cmd=None, obs_rate=None):
            def rates(tt, z):
                dv = ca.DM.zeros(0, 1)
                if wrench is None:  # the law at every stage: the plant gets the integrated lift
                    wrench_now = lift_wrench(z[nx], tau[:3])
                elif lag:
                    v = z[nx + 2 : nx + 2 + nv]
                    wrench_now = actuators.layout.f_wrench(v)
                    dv = (v_cmd - v) / actuators.time_constant
                else:
                    wrench_now = wrench
                xdot = true_rates(tt, z[:nx], wrench_now, tau[3:], th)
                return ca.vertcat(xdot, z[nx + 1], uddot, dv, ca.DM.zeros(0, 1) if obs_rate is None else obs_rate)

            return rates

        def after_step(z, tt, th):
            if not losses:
                return z
            stepped = plant.friction(tt, z[:nx], dt, th) if plant else joint_friction(model, dt)(z[:nx])
            return ca.vertcat(stepped, z[nx:])

        rotor = []
        if live:
            tt, zz, PP, NN = ca.SX.sym("t"), ca.SX.sym("z", nz + nobs), ca.SX.sym("ref", nref), ca.SX.sym("noise", self.nnoise)
            TH = ca.SX.sym("theta", nplant)
            o = law(tt, sensed(zz[:nx], NN), zz[nx], zz[nx + 1], PP, zz[nz:])
            # one call node per stage: generated C holds the law once rather than four times
            rates_fn = ca.Function("stage", [tt, zz, PP, NN, TH], [rates_with(o[0], o[1], TH, obs_rate=o[9])(tt, zz), *o],
                                   {"cse": True, "never_inline": True})
            first = rates_fn(t, X[: nz + nobs], P, noise, theta)  # the measurement held over the step
            out0 = first[1:]
            z = after_step(rkmk4(X[: nz + nobs], t, dt, lambda t_, z_: rates_fn(t_, z_, P, noise, theta)[0], k1=first[0]),
                           t, theta)
        else:
            x_seen = sensed(x, noise)
            out0 = law(t, x_seen, u, udot, P, obs)
            uddot, tau = out0[0], out0[1]
            # the lift held at its value at the start of the period, like the torques (and like a flight
            # controller's command to an external plant); u itself is integrated on
            wrench, v_cmd = lift_wrench(u, tau[:3]), None
            if actuators is not None:
                v_cmd, _, wrench, stage = actuators.layout.f_allocate(u, tau[:3])
                rotor = [actuators.names, X[nx + 2 : nx + 2 + nv] if lag else v_cmd, stage > 1]
                if lag:
                    wrench = actuators.layout.f_wrench(X[nx + 2 : nx + 2 + nv])
            z = self._hold(after_step, rates_with, z0, t, uddot, tau, wrench, v_cmd, theta)
            applied = ca.vertcat(wrench[:3], tau[3:])  # the torques the plant got, and below its lift
            z = ca.vertcat(z, obs + self.period * controller.observer_rate(x_seen, wrench[5], applied, obs))
        stop = ca.logic_or(halted > 0, ca.mmin(out0[7]) <= 0)
        X_next = ca.vertcat(ca.if_else(stop, X[: nz + nobs], z), stop, P, theta)
        rows = _channels(controller, self.tip_frame, t, x, u, out0, rotor, P, plant, theta, self.tool_axis)
        rec = ca.vertcat(*[e for _, e in rows])
        args, names = ([X, t, noise], ["X", "t", "noise"]) if noisy else ([X, t], ["X", "t"])
        step = ca.Function("loop_step", args, [X_next, rec], names, ["X_next", "rec"], {"cse": True})
        record = ca.Function("record", args, [rec], names, ["rec"], {"cse": True})
        return step, record, [c for c, _ in rows]

    def _hold(self, after_step, rates_with, z0, t, uddot, tau, wrench, v_cmd, theta):
        """The state after one control period of dt steps with the law's outputs (and the plant's
        parameters ``theta``) held: one dt step as a function, folded over the period by a mapaccum
        kept as one call node, so the graph (and its build time) does not grow with control_dt / dt."""
        held = [uddot, tau, wrench, ca.DM.zeros(0, 1) if v_cmd is None else v_cmd, theta]
        syms = [ca.SX.sym(f"h{i}", h.numel()) for i, h in enumerate(held)]
        zt = ca.SX.sym("zt", z0.numel() + 1)  # the state and its time, both accumulated
        rates = rates_with(syms[0], syms[1], syms[4], syms[2], syms[3] if v_cmd is not None else None)
        one = ca.Function("hold_step", [zt, *syms], [ca.vertcat(after_step(rkmk4(zt[:-1], zt[-1], self.dt, rates), zt[-1],
                                                                           syms[4]), zt[-1] + self.dt)], {"cse": True})
        steps = int(round(self.period / self.dt))
        fold = one if steps == 1 else one.mapaccum("hold_period", steps, {"never_inline": True})
        return fold(ca.vertcat(z0, t), *held)[:-1, -1]

    # --- running ---------------------------------------------------------------------------------

    def loop_state(self, x0, reference_values=None, lift=None, plant_parameters=None) -> np.ndarray:
        """Loop state at t = 0 from plant state ``x0``: hover lift ``u = m g`` (or ``lift``, N),
        ``u_dot = 0``, motors at the hover allocation, observers at zero estimates; a parametric
        plant's parameters ``plant_parameters`` (default its own; see
        :func:`aeromanip.sim.plant.plant_parameters`)."""
        c, plant = self.controller, self.plant
        model = c.model
        x0 = numbers(x0, "x0 (the plant state)", self.nx).ravel()
        u0 = model.total_mass * model.gravity if lift is None else numbers(lift, "lift", 1).item()
        ref = c.reference.values if reference_values is None else numbers(reference_values, "reference_values", self.nref).ravel()
        theta = np.zeros(0)
        if plant_parameters is not None and not self.nplant:
            raise ArgumentError("plant_parameters: this loop's plant is not parametric (a scenario's [plant] on the "
                                "aeromanip engine makes one)")
        if self.nplant:
            theta = plant.parameters if plant_parameters is None else numbers(plant_parameters, "plant_parameters", self.nplant).ravel()
            if plant.gust is None and plant.split(theta)[2] != 0:
                raise ArgumentError("plant_parameters: a turbulence intensity for a plant without gusts (build the loop "
                                    "with turbulence, any intensity, to vary it)")
        parts = [x0, [u0, 0.0]]
        if self.nv:
            parts.append(self.actuators.hover(u0))
        if self.nobs:
            parts.append(np.array(c.observer_start(x0)).ravel())
        return np.concatenate(parts + [[0.0], ref, theta])

    def _steps(self, duration: float) -> int:
        """The number of record intervals in ``duration`` s."""
        steps = float(numbers(duration, "duration", 1)) / self.record_dt
        if not (np.isfinite(steps) and steps >= 1 and abs(steps - round(steps)) < 1e-9 * max(1.0, steps)):
            raise ArgumentError(f"duration {duration} s must be a positive whole multiple of the record interval "
                                f"{self.record_dt} s")
        return int(round(steps))

    def record_bytes(self, duration: float, runs: int = 1) -> int:
        """Memory (bytes) the records of ``runs`` runs of ``duration`` s take (whole chunks, doubles)."""
        return runs * -(-(self._steps(duration) + 1) // CHUNK) * CHUNK * len(self.names) * 8

    def check_memory(self, duration: float, runs: int = 1) -> None:
        """Raise :class:`ResourceError` before a run whose records would not fit in the memory
        available now."""
        need, have = self.record_bytes(duration, runs), available_memory()
        if have is not None and need > have:
            samples = self._steps(duration) + 1
            raise ResourceError(
                f"record_dt: {runs} run(s) of {duration:g} s recorded every {self.record_dt:g} s keep {samples} samples of "
                f"{len(self.names)} channels each, {need / 1e9:.2f} GB, more than the {have / 1e9:.2f} GB of memory "
                f"available; record less often (a larger record_dt) or fly a shorter duration")

    def _record_step(self) -> ca.Function:
        """(X, t) -> (X after one record interval, the record at t): the loop step, then the other
        steps of the interval folded by a mapaccum kept as one call node (no records inside)."""
        k = self.record_every
        if k == 1:
            return self.step
        X, t = ca.SX.sym("X", self.step.size1_in(0)), ca.SX.sym("t")
        Xt = ca.SX.sym("Xt", X.numel() + 1)  # the loop state and its time, both accumulated
        advance = ca.Function("advance", [Xt], [ca.vertcat(self.step(Xt[:-1], Xt[-1])[0], Xt[-1] + self.period)])
        X1, rec = self.step(X, t)
        Xk = advance.mapaccum("record_interval", k - 1, {"never_inline": True})(ca.vertcat(X1, t + self.period))[:-1, -1]
        return ca.Function("record_step", [X, t], [Xk, rec], ["X", "t"], ["X_next", "rec"])

    def _chunk(self) -> ca.Function:
        key = compiled.settings()
        if key not in self._compiled:
            self._compiled[key] = compiled.compile_function(self._record_step().mapaccum("closed_loop", CHUNK))
        return self._compiled[key]

    def run(self, x0, duration: float, reference_values=None) -> Trajectory:
        """Simulate from plant state ``x0`` for ``duration`` s (see :meth:`loop_state`); samples at
        every record interval, t = 0 to duration (a failed check shows at the first sample after
        it). Refuses a run whose records would not fit in memory (:meth:`check_memory`). Raises
        :class:`SimulationError` naming the time and condition if a monitored check fails."""
        return self.run_loop_state(self.loop_state(x0, reference_values), duration)

    def run_loop_state(self, X0, duration: float) -> Trajectory:
        """As :meth:`run`, from a loop state (see :meth:`loop_state`)."""
        samples = self._steps(duration) + 1
        chunks = -(-samples // CHUNK)
        self.check_memory(duration)
        # CasADi writes into numpy arrays through its buffer interface: no conversion per chunk
        buf, call = self._chunk().buffer()
        X, ts = np.array(X0, float), np.empty(CHUNK)
        X_all, rec = np.empty((CHUNK, X.size)), np.empty((chunks * CHUNK, len(self.names)))
        buf.set_arg(0, memoryview(X))
        buf.set_arg(1, memoryview(ts))
        buf.set_res(0, memoryview(X_all))
        noise = self.plant.noise_samples(chunks * CHUNK) if self.nnoise else None
        halt = self.nx + 2 + self.nv + self.nobs
        for k in range(chunks):
            ts[:] = (k * CHUNK + np.arange(CHUNK)) * self.record_dt
            if noise is not None:  # rows of the C-ordered array are the per-step columns of the input
                buf.set_arg(2, memoryview(noise[k * CHUNK : (k + 1) * CHUNK]))
            buf.set_res(1, memoryview(rec[k * CHUNK : (k + 1) * CHUNK]))
            call()
            X[:] = X_all[-1]
            if X[halt] > 0:  # a check failed: the rest of the run is the frozen state
                rec[(k + 1) * CHUNK :] = rec[(k + 1) * CHUNK - 1]
                break
        data = {k: rec[:samples, i] for i, k in enumerate(self.names)}
        self.raise_on_failed_check(data)
        return Trajectory(self.names, data)

    def run_batch(self, X0s, duration: float, threads: int | None = None) -> np.ndarray:
        """Records of many runs from loop states ``X0s`` (runs x size, see :meth:`loop_state`):
        an array (runs, channels, samples), the runs mapped over ``threads`` (default: all cores).
        Failed checks are not raised; the margins are in the records."""
        X = np.asarray(X0s, float).T
        runs, samples = X.shape[1], self._steps(duration) + 1
        self.check_memory(duration, 2 * runs)  # the chunks' records, then their concatenation
        key = (runs, threads, compiled.settings())
        if key not in self._maps:
            repeated = [1, 2] if self.nnoise else [1]  # every run sees the same time and noise samples
            self._maps[key] = self._chunk().map("runs", "thread", runs, repeated, [],
                                                {"max_num_threads": threads or os.cpu_count() or 1})
        mapped, parts, done = self._maps[key], [], 0
        noise = self.plant.noise_samples(-(-samples // CHUNK) * CHUNK) if self.nnoise else None
        while done < samples:
            ts = (done + np.arange(CHUNK)) * self.record_dt
            extra = [noise[done : done + CHUNK].T] if noise is not None else []
            X_all, rec = mapped(X, ts.reshape(1, -1), *extra)
            parts.append(np.array(rec).reshape(len(self.names), runs, CHUNK)[:, :, : samples - done])
            X = np.array(X_all).reshape(X.shape[0], runs, CHUNK)[:, :, -1]
            done += CHUNK
        return np.concatenate(parts, axis=2).transpose(1, 0, 2)

    def first_failed_check(self, data):
        """(sample index, check) of the first failed run-time check in ``data``, or None."""
        first = None
        for c in self.controller.checks:
            bad = np.flatnonzero(~(data[f"margin_{c.name}"] > 0))
            if bad.size and (first is None or bad[0] < first[0]):
                first = (int(bad[0]), c)
        return first

    def raise_on_failed_check(self, data) -> None:
        """Raise :class:`SimulationError` for the first failed check in ``data`` (with the rotors'
        shortfall before it, if they saturated)."""
        first = self.first_failed_check(data)
        if first is None:
            return
        k, c = first
        t, value = data["t"][k], data[f"value_{c.name}"][k]
        context = ""
        if "saturated" in data and np.any(data["saturated"][:k] > 0):
            sat = data["saturated"][:k] > 0
            context = (f" (the rotors could not produce the commanded lift and torque in {100 * sat.mean():.0f} % of the"
                       f" samples before, first at t = {data['t'][np.argmax(sat)]:.4f} s)")
        raise SimulationError.from_check(c, t, value, context)


def run(controller: Controller, x0, duration: float, dt: float, control_dt: float | None = None,
        tip_frame: str | None = None, actuators: Actuators | None = None, joint_losses: bool = False,
        plant: Plant | None = None, tool_axis=None) -> Trajectory:
    """One run of a closed loop built for it (see :class:`ClosedLoop`; build one and reuse it for
    many runs)."""
    return ClosedLoop(controller, dt, control_dt, tip_frame, actuators, joint_losses, plant, tool_axis=tool_axis).run(x0, duration)
