"""aeromanip.envs: Gymnasium's checker, equality with simulate() for a zero residual, determinism
under a seed, the vector environment equal to single ones run by run (autoreset included), the
wrench and rotor actions against our plant, terminations on a run-time check, errors."""

import re
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import aeromanip
from aeromanip.envs import TrackEnv, TrackVectorEnv
from aeromanip.errors import ArgumentError
from aeromanip.experiment import ActuatorSpec, PlantSpec, SensorSpec, shipped_scenario
from aeromanip.sim.plant import plant_step

REACH = aeromanip.load_scenario(shipped_scenario("reach"))
SHORT = replace(REACH, duration=0.3)


def test_check_env_passes():
    env = gym.make("aeromanip/Track-v0", scenario=SHORT, com_sigma=0.02, rpy_sigma=0.05, joint_sigma=0.05)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.unwrapped.observation_names[:3] == ["com_err_x", "com_err_y", "com_err_z"]


def test_zero_residual_flies_simulate():
    """Every observation of a zero-residual episode is simulate()'s record at that time (the
    held loop, control_dt = dt), and the episode is truncated at the duration."""
    env = TrackEnv(SHORT)
    data = aeromanip.simulate(replace(SHORT, control_dt=SHORT.dt)).data
    names = env.observation_names
    obs, _ = env.reset(seed=0)
    rows = [obs]
    while True:
        obs, reward, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape))
        rows.append(obs)
        assert not terminated and reward < 0
        if truncated:
            break
    got = dict(zip(names, np.array(rows).T))
    assert len(rows) == len(data["t"]) == 301
    joints = env.task.experiment.model.joint_names
    want = {f"com_err_{a}": data[f"com_{a}"] - data[f"com_ref_{a}"] for a in "xyz"}
    want |= {f"tip_err_{a}": data[f"tip_{a}"] - data[f"tip_ref_{a}"] for a in "xyz"}
    want |= {f"r_err_{j}": data[f"r_{j}"] - data[f"r_ref_{j}"] for j in joints}
    want |= {c: data[c] for c in names if c in data}
    want |= {"u": data["u"] / (env.task.experiment.model.total_mass * 9.81), "time_left": 0.3 - data["t"]}
    assert set(want) == set(names)
    for c in names:
        np.testing.assert_allclose(got[c], want[c], rtol=0, atol=1e-12, err_msg=c)


def episode(env, seed, steps, actions_seed=0, options=None):
    obs, _ = env.reset(seed=seed, options=options)
    rng = np.random.default_rng(actions_seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out.append(np.r_[obs, reward, terminated, truncated])
    return out


def test_seeded_episodes_repeat():
    env = TrackEnv(SHORT, com_sigma=0.05, rpy_sigma=0.1, joint_sigma=0.1)
    a, b = episode(env, 7, 20), episode(env, 7, 20)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert np.abs(episode(env, 8, 0)[0] - a[0]).max() > 1e-3  # another seed, other offsets


def test_seeded_plant_variations_and_noise():
    """With a parametric plant and sensors, a seed fixes the links' mass scales and every step's
    noise: the same episode again, another seed another plant and other noise."""
    sc = replace(SHORT, plant=PlantSpec(), sensors=SensorSpec(position=0.002, angular_rate=0.02))
    env = TrackEnv(sc, mass_sigma=0.1)
    a, b, c = episode(env, 3, 20), episode(env, 3, 20), episode(env, 4, 20)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    theta = [env.task.initial_states(np.random.default_rng(s), 1)[0][-env.task.experiment.loop.nplant:] for s in (3, 4)]
    assert np.abs(theta[0] - theta[1]).max() > 1e-3  # the mass parameters differ
    assert np.abs(np.array(a[1:]) - np.array(c[1:])).max() > 1e-6
    quiet = episode(TrackEnv(replace(sc, sensors=None), mass_sigma=0.1), 3, 20)  # the same plant, no noise
    np.testing.assert_array_equal(quiet[0], a[0])
    assert np.abs(np.array(quiet[1:]) - np.array(a[1:])).max() > 1e-6


def test_vector_env_equals_single_envs_run_by_run():
    """Four copies from drawn offsets under random actions, through a truncation and the
    next-step reset: each copy's observations, rewards and flags are a single env's from its
    loop state, bit for bit."""
    options = dict(com_sigma=0.05, rpy_sigma=0.1, joint_sigma=0.1)
    tiny = replace(REACH, duration=0.01)  # 10 steps: truncated at the 10th, reset at the 11th
    venv, env = TrackVectorEnv(4, tiny, **options), TrackEnv(tiny, **options)
    obs, _ = venv.reset(seed=1)
    starts = venv.loop_states
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (11, 4, env.task.na))
    steps = [venv.step(a) for a in actions]
    for i in range(4):
        np.testing.assert_array_equal(env.reset(options={"loop_state": starts[i]})[0], obs[i])
        for k in range(10):
            o, r, te, tr, _ = env.step(actions[k, i])
            np.testing.assert_array_equal(steps[k][0][i], o)
            assert (steps[k][1][i], steps[k][2][i], steps[k][3][i]) == (r, te, tr)
        assert tr and steps[9][3][i]
    o, r, te, tr, _ = steps[10]  # the reset step: first observations of new draws, reward 0
    assert (r == 0).all() and not te.any() and not tr.any()
    np.testing.assert_array_equal(o[:, -1], 0.01)  # time left: the whole episode
    assert np.abs(o - obs).max() > 1e-3


def test_wrench_and_rotor_actions_act_on_the_plant():
    """One step of the wrench action is our plant's step with that wrench; of the rotor action,
    the plant's step with the rotors' wrench (ideal motors, flat rotors: lift and torques)."""
    for kind, sc in (("wrench", SHORT), ("rotors", replace(SHORT, actuators=ActuatorSpec(time_constant=0.0)))):
        env = TrackEnv(sc, action=kind)
        exp = env.task.experiment
        step = plant_step(exp.model, sc.dt)
        env.reset(seed=0)
        X = env.task.initial_states(np.random.default_rng(0), 1)[0]
        env.reset(options={"loop_state": X})
        a = np.random.default_rng(1).uniform(-1, 1, env.task.na)
        env.step(a)
        applied = env.task.applied(a)
        n = exp.model.n
        if kind == "rotors":
            wrench = np.array(exp.actuators.layout.f_wrench(applied[:-n])).ravel()
            w = np.r_[wrench[5], wrench[:3], applied[-n:]]
        else:
            w = applied
        x = np.array(step(X[: exp.loop.nx], w)).ravel()
        np.testing.assert_allclose(env._X[: exp.loop.nx], x, rtol=0, atol=1e-12)


def test_a_failed_check_terminates_and_names_it():
    env = TrackEnv(replace(REACH, duration=2.0), action="wrench")
    env.reset(seed=0)
    a = np.zeros(env.task.na)
    a[1] = 1.0  # a constant roll torque: the vehicle turns over
    for _ in range(2000):
        _, _, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            break
    assert terminated and info["check"] == "rotation_error" and "reached pi" in info["message"]


@pytest.mark.parametrize("kwargs, match", [
    (dict(action="torque"), "action: expected one of residual, wrench, rotors"),
    (dict(action="rotors"), r"rotor commands need rotors \(\[actuators\]"),
    (dict(com_sigma=-1.0), "com_sigma: must be a number >= 0"),
    (dict(mass_sigma=0.1), r"mass_sigma: needs a parametric plant"),
    (dict(reward_weights={"speed": 1.0}), r"reward_weights.speed: unknown"),
    (dict(scenario=3), "scenario: expected a Scenario"),
    (dict(action_scale=(1.0, 0.0, 1.0)), "action_scale: must be 3 numbers > 0"),
    (dict(action_scale=(1.0, 2.0)), "action_scale must have 3 entries"),
])
def test_bad_options_are_named(kwargs, match):
    with pytest.raises(ArgumentError, match=match):
        TrackEnv(**({"scenario": SHORT} | kwargs))


def test_make_vec_and_bad_actions():
    venv = gym.make_vec("aeromanip/Track-v0", num_envs=2, vectorization_mode="vector_entry_point", scenario=SHORT)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (2, len(venv.unwrapped.observation_names))
    with pytest.raises(ArgumentError, match=r"actions: expected shape \(2, 6\)"):
        venv.step(np.zeros((2, 5)))



def test_readme_example_runs():
    text = (Path(__file__).parents[1] / "README.md").read_text()
    section = text.split("## Reinforcement learning: Gymnasium environments\n", 1)[1].split("\n## ", 1)[0]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["reward"] < 0 and not ns["terminated"] and ns["obs"].shape == (64, len(ns["env"].unwrapped.observation_names))
