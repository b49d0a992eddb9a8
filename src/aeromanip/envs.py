"""Gymnasium environments: a scenario as the task, the backstepping law as the baseline an agent acts on.

Importing this module registers ``aeromanip/Track-v0`` (:class:`TrackEnv`; ``gymnasium.make(
"aeromanip/Track-v0", scenario="touch")`` (default ``"reach"````) and its vector form (:class:`TrackVectorEnv`, also as
``gymnasium.make_vec("aeromanip/Track-v0", num_envs=64, vectorization_mode="vector_entry_point")``).

One environment step is one control period of the scenario's closed loop (its ``control_dt``, else
``dt``, held: the loop of ``simulate()`` with ``control_dt`` set) with the action held over it.
Actions (``action=``), in [-1, 1] and scaled by ``action_scale`` (see :data:`DEFAULT_SCALES`):

* ``"residual"``: added to the law's outputs ``(u_ddot, tau_R, tau_r)``: N/s^2, N m, N m (N);
  zero is the law itself, so a zero action flies exactly the scenario;
* ``"wrench"``: the lift ``m g (1 + s a_0)`` and torques ``s a`` applied instead of the law's
  (allocated to the rotors with ``[actuators]``);
* ``"rotors"``: with ``[actuators]``, each rotor's command from its least (-1) to its largest (+1)
  speed (thrust, for rotors known by thrust), and the joint torques ``s a``.

The observation (``env.observation_names`` names each entry) is, after the step: the CoM error
``com_err_*`` (m, world), the base origin's velocity ``v_*`` (m/s, world), the attitude
``q*`` and its reference ``q_ref_*`` (quaternions), the body rates ``omega_*`` (rad/s), per joint
the error ``r_err_<joint>`` and rate ``rdot_<joint>``, the lift ``u`` over ``m g``, with a tip
reference the tip error ``tip_err_*`` (m), and the time left ``time_left`` (s). It is the true
state's (``[sensors]`` noise enters the law only).

Reward: ``-(w_com e_com^2 + w_attitude e_att^2 + w_joint e_joint^2 + w_tip e_tip^2 + w_action |a|^2)``
after the step, with the CoM, attitude (rad), largest joint and tip errors and the normalized
action; weights ``reward_weights`` (:data:`DEFAULT_WEIGHTS`). An episode terminates when a
run-time check of the law fails (``info["check"]`` names it) and is truncated at the scenario's
duration.

``reset(seed=...)`` draws the initial offsets (Gaussian around the scenario's ``[initial]``, standard
deviations ``com_sigma`` m, ``rpy_sigma`` rad, ``joint_sigma``), with a parametric ``[plant]``
the links' mass scales (``mass_sigma``, relative) and the sensor noise of every step, all from
the environment's generator.

The step, the law at the new state, its record, the observation and the reward are one CasADi
function, compiled to C (:mod:`aeromanip.compiled`); the vector environment maps it over its
copies (``Function.map``), one compiled call per step of all copies.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import casadi as ca
import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

import aeromanip.compiled as compiled
from aeromanip.errors import ArgumentError, numbers
from aeromanip.experiment import Scenario, build, load_scenario, shipped_scenario
from aeromanip.sim.channels import outcome_metrics
from aeromanip.sim.closed_loop import ACTIONS
from aeromanip.experiment.sampling import gaussian_offsets

DEFAULT_WEIGHTS = {"com": 1.0, "attitude": 0.1, "joint": 0.1, "tip": 1.0, "action": 0.01}
#: action scales per kind: (u_ddot N/s^2 or lift fraction, base torque N m, joint torque N m)
DEFAULT_SCALES = {"residual": (20.0, 0.5, 0.5), "wrench": (0.5, 0.5, 0.5), "rotors": (1.0, 1.0, 0.5)}  # rotors: the last only
ATTITUDE_TOL, COM_TOL = 0.05, 0.01  # outcome_metrics' "inside" tolerances, which the reward does not use


def _scenario(scenario) -> Scenario:
    """A Scenario, the scenario of a TOML file, or a shipped one by name."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, Path)):
        path = Path(scenario)
        named = shipped_scenario(str(scenario))
        return load_scenario(named if not path.exists() and path.suffix == "" and named.exists() else path)
    raise ArgumentError(f"scenario: expected a Scenario, a TOML file or a shipped name (reach, touch), got {scenario!r}")


class TrackTask:
    """What the single and the vector environment share: the built scenario, the spaces' layout,
    the symbolic environment step and the draws of a reset (see the module's docstring)."""

    def __init__(self, scenario="reach", action: str = "residual", action_scale=None, reward_weights=None,
                 com_sigma: float = 0.0, rpy_sigma: float = 0.0, joint_sigma: float = 0.0, mass_sigma: float = 0.0):
        sc = _scenario(scenario)
        if action not in ACTIONS:
            raise ArgumentError(f"action: expected one of {', '.join(ACTIONS)}, got {action!r}")
        if sc.plant is not None and sc.plant.engine == "mujoco":
            raise ArgumentError("scenario: the MuJoCo engine steps from Python; the environments need the aeromanip engine")
        if sc.control_dt is None and sc.actuators is None:
            sc = replace(sc, control_dt=sc.dt)  # the held loop: the action is held over the period
        weights = dict(DEFAULT_WEIGHTS)
        for k, v in (reward_weights or {}).items():
            if k not in weights:
                raise ArgumentError(f"reward_weights.{k}: unknown (known: {', '.join(weights)})")
            weights[k] = float(v)
        for name, sigma in (("com_sigma", com_sigma), ("rpy_sigma", rpy_sigma), ("joint_sigma", joint_sigma),
                            ("mass_sigma", mass_sigma)):
            if isinstance(sigma, bool) or not isinstance(sigma, (int, float)) or not (np.isfinite(sigma) and sigma >= 0):
                raise ArgumentError(f"{name}: must be a number >= 0, got {sigma!r}")
        self.scenario, self.experiment = sc, build(sc)
        exp, loop = self.experiment, self.experiment.loop
        if mass_sigma > 0 and (exp.plant is None or exp.plant.parameters is None):
            raise ArgumentError("mass_sigma: needs a parametric plant (a [plant] table in the scenario)")
        self.action, self.weights = action, weights
        self.sigmas = (float(com_sigma), float(rpy_sigma), float(joint_sigma), float(mass_sigma))
        self.step_fn = loop.acting_step(action)
        self.period, self.steps = loop.period, int(round(sc.duration / loop.period))
        model = exp.model
        self.n, self.na, self.nX, self.nnoise = model.n, loop.action_size(action), self.step_fn.nnz_in(0), loop.nnoise
        self._offset, self._scale = self._action_map(action_scale)
        self.halted = loop.nx + 2 + loop.nv + loop.nobs  # index of the loop state's halted flag
        self.observation_names = self._observation_names()
        self.observe_fn, self.fn = self._functions()

    def _action_map(self, scale):
        """(offset, scale) with physical action = offset + scale * a for a in [-1, 1]."""
        exp, n, kind = self.experiment, self.n, self.action
        s = DEFAULT_SCALES[kind] if scale is None else numbers(scale, "action_scale", 3)
        if scale is not None and not (s > 0).all():
            raise ArgumentError(f"action_scale: must be 3 numbers > 0 (u_ddot or lift, base torque, joint torque), got {scale!r}")
        hover = exp.model.total_mass * exp.model.gravity
        if kind == "rotors":
            layout = exp.actuators.layout
            lo, hi = (np.sqrt(b) if layout.speed_based else b for b in layout.bounds)
            return np.r_[(hi + lo) / 2, np.zeros(n)], np.r_[(hi - lo) / 2, np.full(n, float(s[2]))]
        base = np.r_[0.0 if kind == "residual" else hover, np.zeros(3 + n)]
        first = float(s[0]) * (1.0 if kind == "residual" else hover)
        return base, np.r_[first, np.full(3, float(s[1])), np.full(n, float(s[2]))]

    def _observation_names(self) -> list[str]:
        joints = self.experiment.model.joint_names
        names = [f"com_err_{a}" for a in "xyz"] + [f"v_{a}" for a in "xyz"] + [f"q{a}" for a in "wxyz"]
        names += [f"q_ref_{a}" for a in "wxyz"] + [f"omega_{a}" for a in "xyz"]
        names += [f"r_err_{j}" for j in joints] + [f"rdot_{j}" for j in joints] + ["u"]
        names += [f"tip_err_{a}" for a in "xyz"] if "tip_ref_x" in self.experiment.loop.names else []
        return names + ["time_left"]

    def _observe(self, ch: dict, t):
        """The observation entries (in :attr:`observation_names` order) of a record's channels ``ch``."""
        model, out = self.experiment.model, []
        hover = model.total_mass * model.gravity
        for name in self.observation_names:
            if name.startswith(("com_err_", "tip_err_", "r_err_")):
                head, axis = name.split("_err_", 1)
                out.append(ch[f"{head}_{axis}"] - ch[f"{head}_ref_{axis}"])
            elif name == "u":
                out.append(ch["u"] / hover)
            elif name == "time_left":
                out.append(self.steps * self.period - t)
            else:
                out.append(ch[name])
        return ca.vertcat(*out)

    def _functions(self) -> tuple[ca.Function, ca.Function]:
        """``track_observe``: (X, t, P) -> (observation, the checks' margins and values) at loop
        state X and time t, from the law there and its record; ``track_env``: one packed column
        ``(X, t, a, noise, P)`` -> ``(X_next, obs, reward, terminated)``, the step from X at t with
        normalized action a, then ``track_observe`` and the reward at the new state."""
        loop, controller = self.experiment.loop, self.experiment.controller
        nx, P = loop.nx, controller.reference.symbol
        X, t, a, noise = ca.SX.sym("X", self.nX), ca.SX.sym("t"), ca.SX.sym("a", self.na), ca.SX.sym("noise", self.nnoise)
        nz = nx + 2 + loop.nv
        law = controller.law(t, X[:nx], X[nx], X[nx + 1], P, X[nz : nz + loop.nobs])
        rec = loop.record(X, t, ca.vertcat(*[ca.vec(o) for o in law]), P)
        ch = dict(zip(loop.names, ca.vertsplit(rec)))
        com, att, joint, tip, *_ = outcome_metrics(loop.channels, rec, (ATTITUDE_TOL, COM_TOL))
        w = self.weights
        cost = w["com"] * com**2 + w["attitude"] * att**2 + w["joint"] * joint**2 + (0 if tip is None else w["tip"] * tip**2)
        checks = [ch[f"{k}_{c.name}"] for k in ("margin", "value") for c in controller.checks]
        observe = ca.Function("track_observe", [X, t, P], [self._observe(ch, t), cost, ca.vertcat(*checks)], {"cse": True})
        extra = [noise] if self.nnoise else []
        X1 = self.step_fn(X, t, controller.jet(t, P), *extra, ca.DM(self._offset) + ca.DM(self._scale) * a)[0]
        obs1, cost1, _ = observe(X1, t + self.period, P)
        out = ca.vertcat(X1, obs1, -(cost1 + w["action"] * ca.sumsqr(a)), X1[self.halted] > 0)
        return observe, ca.Function("track_env", [ca.vertcat(X, t, a, noise, P)], [out], {"cse": True})

    def applied(self, a) -> np.ndarray:
        """The physical action (see the module's docstring) of a normalized one in [-1, 1]."""
        return self._offset + self._scale * np.asarray(a, float)

    def observe(self, X, t: float) -> np.ndarray:
        """The observation at loop state X and time t (s)."""
        return np.array(self.observe_fn(X, t, self.experiment.reference.values)[0]).ravel()

    def stop_info(self, X, t: float) -> dict:
        """The failed check at the frozen loop state X of the step that started at t (s): ``check``
        (its name), ``time`` (s), ``message`` (as :class:`aeromanip.SimulationError` words it)."""
        from aeromanip.errors import SimulationError

        checks = self.experiment.controller.checks
        mv = np.array(self.observe_fn(X, t, self.experiment.reference.values)[2]).ravel()
        k = int(np.argmax(~(mv[: len(checks)] > 0)))
        return {"check": checks[k].name, "time": t,
                "message": str(SimulationError.from_check(checks[k], t, mv[len(checks) + k]))}

    @property
    def layout(self) -> dict[str, slice]:
        """Slices of the packed input and output columns of :attr:`fn` by name."""
        nX, na, nn, no = self.nX, self.na, self.nnoise, len(self.observation_names)
        return {"X": slice(0, nX), "t": slice(nX, nX + 1), "a": slice(nX + 1, nX + 1 + na),
                "noise": slice(nX + 1 + na, nX + 1 + na + nn), "P": slice(nX + 1 + na + nn, None),
                "X_next": slice(0, nX), "obs": slice(nX, nX + no), "reward": nX + no, "terminated": nX + no + 1}

    def spaces(self):
        """(observation space, action space) of one environment."""
        obs = gym.spaces.Box(-np.inf, np.inf, (len(self.observation_names),), np.float64)
        return obs, gym.spaces.Box(-1.0, 1.0, (self.na,), np.float64)

    def initial_states(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """``count`` loop states at t = 0 (rows) drawn from ``rng``: offsets, then mass scales."""
        exp, (com_s, rpy_s, joint_s, mass_s) = self.experiment, self.sigmas
        off = gaussian_offsets(exp, count, com_s, rpy_s, joint_s, rng)
        omega, ref = np.asarray(exp.scenario.initial.omega_offset, float), exp.reference.values
        rows = []
        for k in range(count):
            x0 = np.array(exp.initial_state_fn(off["com_offsets"][k], off["rpy_offsets"][k], off["joint_offsets"][k],
                                               omega, ref)).ravel()
            theta = None
            if mass_s > 0:
                links = list(exp.plant_description.bodies)
                scale = 1 + mass_s * rng.standard_normal(len(links))
                if (scale <= 0).any():
                    raise ArgumentError(f"mass_sigma: {mass_s:g} drew a non-positive mass scale; use a smaller one")
                theta = exp.plant_parameters(mass_scale=dict(zip(links, scale.tolist())))
            rows.append(exp.loop.loop_state(x0, plant_parameters=theta))
        return np.array(rows)

    def noise(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """One step's sensor noise for ``count`` copies (rows; none without ``[sensors]``)."""
        if not self.nnoise:
            return np.zeros((count, 0))
        return rng.standard_normal((count, self.nnoise)) * self.experiment.plant.noise


class _Batch:
    """The compiled environment function over ``count`` copies, called through CasADi's buffer
    interface on one packed input (rows: copies) and one packed output."""

    def __init__(self, task: TrackTask, count: int):
        fn = task.fn if count == 1 else task.fn.map(count)
        self.call = compiled.BufferedCall.of(compiled.compile_function(fn))
        self.inp = self.call.inp.reshape(count, -1)
        self.out = self.call.out.reshape(count, -1)
        self.inp[:, task.layout["P"]] = task.experiment.reference.values


class TrackEnv(gym.Env):
    """One copy of a scenario's closed loop as a Gymnasium environment (see :mod:`aeromanip.envs`)."""

    metadata = {"render_modes": []}

    def __init__(self, scenario="reach", action: str = "residual", **options):
        self.task = TrackTask(scenario, action, **options)
        self.observation_space, self.action_space = self.task.spaces()
        self.observation_names = self.task.observation_names
        self._batch = _Batch(self.task, 1)
        self._X, self._t, self._k = None, 0.0, 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode: a loop state drawn from the environment's generator (seeded by
        ``seed``), or ``options["loop_state"]`` (a :class:`TrackVectorEnv` copy's, say)."""
        super().reset(seed=seed)
        if options and "loop_state" in options:
            X = np.array(options["loop_state"], float)
            if X.shape != (self.task.nX,):
                raise ArgumentError(f"options.loop_state: expected {self.task.nX} numbers, got shape {X.shape}")
            self._X = X
        else:
            self._X = self.task.initial_states(self.np_random, 1)[0]
        self._t, self._k = 0.0, 0
        return self.task.observe(self._X, 0.0), {}

    def step(self, action):
        if self._X is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        task, b, at = self.task, self._batch, self.task.layout
        a = np.asarray(action, float)
        if a.shape != (task.na,):
            raise ArgumentError(f"action: expected {task.na} values in [-1, 1], got shape {a.shape}")
        row = b.inp[0]
        row[at["X"]], row[at["t"]], row[at["a"]] = self._X, self._t, np.clip(a, -1.0, 1.0)
        row[at["noise"]] = task.noise(self.np_random, 1)[0]
        b.call.call()
        out = b.out[0]
        self._X, self._k = out[at["X_next"]].copy(), self._k + 1
        self._t = self._k * task.period
        terminated = bool(out[at["terminated"]])
        truncated = not terminated and self._k >= task.steps
        info = task.stop_info(self._X, self._t - task.period) if terminated else {}
        return out[at["obs"]].copy(), float(out[at["reward"]]), terminated, truncated, info


class TrackVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`TrackEnv`'s task stepped together by one compiled call of the
    environment function mapped over the copies. Copies that end an episode are reset at the next
    step (Gymnasium's next-step autoreset: that step returns their first observation, reward 0).
    Each copy equals a :class:`TrackEnv` started from the same loop state, step by step."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 64, scenario="reach", action: str = "residual", **options):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ArgumentError(f"num_envs: must be a whole number >= 1, got {num_envs!r}")
        self.task = TrackTask(scenario, action, **options)
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = self.task.spaces()
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.observation_names = self.task.observation_names
        self._batch = _Batch(self.task, num_envs)
        self._X = np.zeros((num_envs, self.task.nX))
        self._k = np.zeros(num_envs, dtype=np.int64)
        self._autoreset = np.zeros(num_envs, dtype=bool)

    @property
    def loop_states(self) -> np.ndarray:
        """The copies' loop states (rows, a copy)."""
        return self._X.copy()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start every copy from loop states drawn from the environment's generator (``seed``)."""
        super().reset(seed=seed)
        self._X = self.task.initial_states(self.np_random, self.num_envs)
        self._k[:], self._autoreset[:] = 0, False
        return np.stack([self.task.observe(X, 0.0) for X in self._X]), {}

    def step(self, actions):
        task, b, at = self.task, self._batch, self.task.layout
        a = np.asarray(actions, float)
        if a.shape != (self.num_envs, task.na):
            raise ArgumentError(f"actions: expected shape {(self.num_envs, task.na)}, got {a.shape}")
        b.inp[:, at["X"]] = self._X
        b.inp[:, at["t"]] = (self._k * task.period)[:, None]
        b.inp[:, at["a"]] = np.clip(a, -1.0, 1.0)
        b.inp[:, at["noise"]] = task.noise(self.np_random, self.num_envs)
        b.call.call()
        X = b.out[:, at["X_next"]].copy()
        obs, reward = b.out[:, at["obs"]].copy(), b.out[:, at["reward"]].copy()
        terminated = b.out[:, at["terminated"]] > 0
        k = self._k + 1
        truncated = ~terminated & (k >= task.steps)
        infos = {}
        if terminated.any():
            infos["check"] = np.array([task.stop_info(X[i], (k[i] - 1) * task.period)["check"] if terminated[i] else ""
                                       for i in range(self.num_envs)], dtype=object)
            infos["_check"] = terminated.copy()
        done = self._autoreset  # ended at the last step: reset now instead of stepped
        if done.any():
            X[done] = task.initial_states(self.np_random, int(done.sum()))
            obs[done] = [task.observe(x, 0.0) for x in X[done]]
            k[done], reward[done], terminated[done], truncated[done] = 0, 0.0, False, False
        self._X, self._k, self._autoreset = X, k, terminated | truncated
        return obs, reward, terminated, truncated, infos


gym.register(id="aeromanip/Track-v0", entry_point="aeromanip.envs:TrackEnv",
             vector_entry_point="aeromanip.envs:TrackVectorEnv")
