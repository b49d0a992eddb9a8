"""The parametric plant (issue 11): a [plant] on the aeromanip engine carries the true vehicle's
bodies, wind and turbulence in the loop state, so one loop flies every variant exactly as the loop
built with that variant's numbers does."""

from dataclasses import replace

import numpy as np
import pytest

from aeromanip.errors import ArgumentError
from aeromanip.experiment import PayloadSpec, WindSpec, build
from aeromanip.sim.closed_loop import ClosedLoop
from hextilt_plant import BASE, TIP, scenario

LINK1, LINK2, LINK3 = (f"flying_arm_5__link_{k}" for k in (1, 2, 3))
PAYLOAD = (PayloadSpec(TIP, 0.05, 1.0),)
COMMON = {"duration": 2.0, "joint_friction": True, "payload": PAYLOAD}  # the loop's structure: losses, pick-up time, gusts
VARIANTS = {
    "heavier, stiffer, windy": {"mass_scale": 1.1, "inertia_scale": 0.8, "wind": WindSpec(force=(1.0, 0.0, 0.0), turbulence=0.3)},
    "per link": {"mass_scale": {BASE: 1.1, LINK3: 0.9}, "inertia_scale": {LINK2: 1.3},
                 "com_shift": {BASE: (0.01, 0.0, -0.005), LINK1: (0.0, 0.02, 0.0)},
                 "wind": WindSpec(force=(0.0, -0.5, 0.3), turbulence=0.5)},
}


@pytest.fixture(scope="module")
def parametric():
    """The nominal vehicle with a payload, joint losses and gusts: every variant below flies on its loop."""
    return build(scenario(wind=WindSpec(turbulence=0.5), **COMMON))


@pytest.mark.parametrize("name", VARIANTS)
def test_one_loop_flies_each_variant_as_the_loop_built_for_it(parametric, name):
    """The variant's numbers in the parametric loop's state against a loop with the variant's
    models compiled in (the plant as built before parameters were inputs): every channel agrees to
    round-off, and the variant does change the run."""
    v = VARIANTS[name]
    exp = build(scenario(**COMMON, **v))
    sc = exp.scenario
    baked = ClosedLoop(exp.controller, sc.dt, sc.control_dt, None, None, True, replace(exp.plant, parameters=None))
    assert baked.nplant == 0 and parametric.loop.nplant > 0
    theta = parametric.plant_parameters(mass_scale=v["mass_scale"], inertia_scale=v["inertia_scale"],
                                        com_shift=v.get("com_shift", ()), wind=v["wind"].force, turbulence=v["wind"].turbulence)
    x0 = parametric.initial_state()
    got = parametric.loop.run_loop_state(parametric.loop.loop_state(x0, plant_parameters=theta), sc.duration).data
    want = baked.run(x0, sc.duration).data
    nominal = parametric.loop.run(x0, sc.duration).data
    for k in want:
        scale = max(1.0, np.abs(want[k]).max())
        np.testing.assert_allclose(got[k], want[k], rtol=0, atol=1e-10 * scale, err_msg=k)
    # the variant's weight and wind move the force estimates by a tenth of a newton and more
    assert max(np.abs(nominal[f"d_{a}"] - want[f"d_{a}"]).max() for a in "xyz") > 0.1
    # the payload changes the bodies at its time: the true CoM drops then
    t = want["t"]
    drop = want["true_com_z"] - want["com_z"]
    assert np.ptp(drop[t < 1.0]) < np.abs(drop[t >= 1.0] - drop[0]).max()


def test_the_parameters_hold_the_payload_as_a_point_mass(parametric):
    """Layout: 10 per body, the wind, the turbulence, 10 per body per payload; the payload's change
    is a point mass at the tip frame's origin in the body that carries it."""
    plant = parametric.plant
    tree = plant.model.description.tree
    nb = 10 * (tree.n + 1)
    theta = parametric.plant_parameters(wind=(1.0, 2.0, 3.0), turbulence=0.7)
    assert theta.size == plant.nparameters == 2 * nb + 4
    bodies, wind, turbulence, (change,) = plant.split(theta)
    np.testing.assert_array_equal(bodies, plant.model.inertial_parameters)
    assert list(wind) == [1.0, 2.0, 3.0] and turbulence == 0.7
    frame = tree.frames[TIP]
    k, p, m = frame.body, frame.pose[:3, 3], 0.05
    expected = np.zeros((tree.n + 1, 10))
    I = m * (p @ p * np.eye(3) - np.outer(p, p))
    expected[k] = [m, *(m * p), I[0, 0], I[0, 1], I[1, 1], I[0, 2], I[1, 2], I[2, 2]]
    np.testing.assert_allclose(change.reshape(-1, 10), expected, rtol=0, atol=1e-15)
    assert k > 0  # on the last moving body of the arm


def test_loop_states_refuse_parameters_they_cannot_use(parametric):
    x0 = parametric.initial_state()
    with pytest.raises(ArgumentError, match=rf"plant_parameters must have {parametric.plant.nparameters} entries, got 3"):
        parametric.loop.loop_state(x0, plant_parameters=[1.0, 2.0, 3.0])
    nominal = build(replace(scenario(), plant=None))
    with pytest.raises(ArgumentError, match=r"plant_parameters: this loop's plant is not parametric"):
        nominal.loop.loop_state(nominal.initial_state(), plant_parameters=[1.0])
    calm = build(scenario(duration=2.0))
    with pytest.raises(ArgumentError, match=r"plant_parameters: a turbulence intensity for a plant without gusts"):
        calm.loop.loop_state(x0, plant_parameters=calm.plant_parameters(turbulence=0.5))
