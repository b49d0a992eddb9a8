"""Sweeps over the plant (issue 11): one compiled loop samples masses, inertias, CoM shifts, wind
and turbulence per run; each run equals the single simulation of its variant, and the sampled
values act on the plant as physics says they must."""

from dataclasses import replace

import numpy as np
import pytest

from aeromanip.dynamics.com import com_map
from aeromanip.errors import ArgumentError
from aeromanip.experiment import PlantSpec, WindSpec, build, simulate
from aeromanip.lie.so3 import rot_from_quat
from aeromanip.sweep import sweep
from hextilt_plant import BASE, scenario


LINK2 = "flying_arm_5__link_2"


@pytest.fixture(scope="module")
def swept():
    """Three runs with every kind of sample, on the nominal law's loop (no turbulence in the scenario)."""
    sc = scenario(estimate=(), duration=1.0)
    plant = {"mass_scale": {BASE: [1.1, 0.95, 1.0], LINK2: 1.2}, "inertia_scale": [1.0, 1.2, 0.9],
             "com_shift": {BASE: [[0.01, 0.0, 0.0], [0.0, -0.01, 0.0], [0.0, 0.0, 0.0]]},
             "wind": [[1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.0]], "turbulence": [0.0, 0.0, 0.4]}
    return sc, plant, sweep(sc, plant=plant)


def test_each_run_equals_the_simulation_of_its_variant(swept):
    sc, plant, res = swept
    assert not res.stopped.any()
    for k in range(3):
        spec = PlantSpec(mass_scale={BASE: plant["mass_scale"][BASE][k], LINK2: 1.2},
                         inertia_scale=plant["inertia_scale"][k], com_shift={BASE: plant["com_shift"][BASE][k]},
                         wind=WindSpec(force=plant["wind"][k], turbulence=plant["turbulence"][k]))
        single = simulate(replace(sc, plant=spec)).summary
        assert res.final_com_error_m[k] == pytest.approx(single["final_com_error_m"], rel=1e-9)
        assert res.max_com_error_m[k] == pytest.approx(single["max_com_error_m"], rel=1e-9)
        assert res.final_joint_error_rad[k] == pytest.approx(single["final_joint_error_rad"], rel=1e-9)
    assert len(set(res.final_com_error_m.round(6))) == 3  # the samples made the runs differ


def test_sampled_values_are_in_the_result_and_its_csv(swept, tmp_path):
    _, plant, res = swept
    np.testing.assert_array_equal(res.plant[f"mass_scale_{BASE}"], plant["mass_scale"][BASE])
    np.testing.assert_array_equal(res.plant[f"mass_scale_{LINK2}"], [1.2] * 3)
    np.testing.assert_array_equal(res.plant["inertia_scale"], plant["inertia_scale"])
    np.testing.assert_array_equal(res.plant[f"com_shift_{BASE}_y"], [0.0, -0.01, 0.0])
    np.testing.assert_array_equal(res.plant["wind_y"], [0.0, 0.5, 0.0])
    np.testing.assert_array_equal(res.plant["turbulence"], plant["turbulence"])
    res.to_csv(tmp_path / "sweep.csv")
    head, *rows = (tmp_path / "sweep.csv").read_text().splitlines()
    head = head.split(",")
    assert len(rows) == 3 and head.index(f"mass_scale_{BASE}") < head.index("final_com_error_m")
    assert {"wind_x", "wind_y", "wind_z", "turbulence", f"com_shift_{BASE}_z"} <= set(head)
    assert float(rows[1].split(",")[head.index("wind_y")]) == 0.5


def test_mass_and_wind_samples_act_as_physics_predicts():
    """Every link's mass scaled by s and a wind F on the base: the force observer ends at the
    disturbance on the CoM, F - (s - 1) m g e_z, and the estimating law at the reference; the
    nominal law's final error is linear in the disturbance (twice the mass error or the wind, twice
    the error; the opposite one, the same size)."""
    s = np.array([1.05, 1.1, 0.95, 1.0, 1.0, 1.0])
    wind = np.array([[0.0, 0.0, 0.0]] * 3 + [[0.5, 0.0, 0.0], [1.0, 0.0, 0.0], [-0.5, 0.0, 0.0]])
    plant = {"mass_scale": s, "wind": wind}
    sc = scenario(duration=4.0)
    exp = build(sc)
    res = sweep(sc, plant=plant)
    assert res.final_com_error_m.max() < 1e-3 and res.final_joint_error_rad.max() < 1e-3
    # the estimates at the end, from the same loop states the sweep flies
    x0 = exp.initial_state()
    X0s = [exp.loop.loop_state(x0, plant_parameters=exp.plant_parameters(mass_scale=s[k], wind=wind[k])) for k in range(6)]
    rec = exp.loop.run_batch(X0s, sc.duration)
    col = {name: i for i, name in enumerate(exp.loop.names)}
    d = np.stack([rec[:, col[f"d_{a}"], -1] for a in "xyz"], axis=1)
    m, g = exp.model.total_mass, exp.model.gravity
    np.testing.assert_allclose(d, wind - np.outer(s - 1, [0.0, 0.0, m * g]), rtol=0, atol=1e-4)
    # the torque observer: nothing for a uniform scale (every link's CoM stays), the wind's
    # -S^T R^T F at the base origin (ESTIMATION.md section 1) at the final pose
    names = [c for c in exp.loop.names if c.startswith("dtau_")]
    d_tau = np.stack([rec[:, col[c], -1] for c in names], axis=1)
    assert np.abs(d_tau[:3]).max() < 1e-6
    for k in range(3, 6):
        R = np.array(rot_from_quat(rec[k, [col[f"q{a}"] for a in "wxyz"], -1]))
        S = np.array(com_map(exp.model)(rec[k, [col[f"r_{j}"] for j in exp.model.joint_names], -1]))
        np.testing.assert_allclose(d_tau[k], -S.T @ R.T @ wind[k], rtol=0, atol=1e-4)
        assert np.abs(d_tau[k]).max() > 1e-2

    nominal = sweep(replace(sc, controller=replace(sc.controller, estimate=(), gains=())), plant=plant).final_com_error_m
    assert nominal.min() > 1e-2
    np.testing.assert_allclose(nominal[[1, 4]] / nominal[[0, 3]], 2.0, rtol=0.02)
    np.testing.assert_allclose(nominal[[2, 5]] / nominal[[0, 3]], 1.0, rtol=0.02)


def test_a_sweep_over_the_plant_needs_a_parametric_loop():
    sc = scenario(estimate=(), duration=1.0)
    with pytest.raises(ArgumentError, match=r"plant: .* has no \[plant\] table.*add a \[plant\] table"):
        sweep(replace(sc, plant=None), plant={"mass_scale": [1.0, 1.1]})
    with pytest.raises(ArgumentError, match=r'on the mujoco engine.*set \[plant\] engine = "aeromanip"'):
        sweep(replace(sc, plant=PlantSpec(engine="mujoco")), plant={"mass_scale": [1.0, 1.1]})


BAD = {
    "not_a_dict": ([1.1], r"plant: expected a dict with keys among mass_scale, inertia_scale, com_shift, wind, turbulence"),
    "unknown_key": ({"mass": 1.1}, r"plant: unknown key 'mass' \(known: mass_scale,"),
    "unknown_link": ({"mass_scale": {"arm": 1.1}},
                     rf"plant.mass_scale.arm: no link 'arm' in .*hextilt_flying_arm_5.urdf \(links: {BASE}, flying_arm_5__base_link,"),
    "shift_unknown_link": ({"com_shift": {"arm": [0, 0, 0]}}, r"plant.com_shift.arm: no link 'arm'"),
    "shift_not_a_table": ({"com_shift": [0.01, 0, 0]}, r"plant.com_shift: expected a table \{link: values\}, got list"),
    "scale_rows": ({"mass_scale": np.ones((2, 3))}, r"plant.mass_scale: expected 2 rows \(runs\) of 8 factors \(links "),
    "scale_3d": ({"mass_scale": np.ones((2, 8, 1))}, r"plant.mass_scale: expected a number, 2 numbers"),
    "runs_disagree": ({"mass_scale": [1.0, 1.1], "wind": np.zeros((3, 3))}, r"plant.wind: expected 3 numbers .* or 2 rows of 3, got shape \(3, 3\)"),
    "wind_size": ({"wind": [1.0, 0.0]}, r"plant.wind: expected 3 numbers \(N, world frame\)"),
    "zero_scale": ({"mass_scale": [1.0, 0.0]}, r"plant.mass_scale: run 1: the factor must be positive, got 0"),
    "negative_link_scale": ({"inertia_scale": {LINK2: [1.0, -0.5]}}, rf"plant.inertia_scale.{LINK2}: run 1: the factor must be positive, got -0.5"),
    "negative_turbulence": ({"turbulence": [0.1, -0.1]}, r"plant.turbulence: run 1: the intensity must not be negative, got -0.1"),
    "not_numbers": ({"wind": ["a", 0, 0]}, r"plant.wind must be numbers, got 'a'"),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_plant_samples_are_named(case):
    value, message = BAD[case]
    with pytest.raises(ArgumentError, match=message):
        sweep(scenario(estimate=(), duration=1.0), plant=value)
