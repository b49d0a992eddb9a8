"""experiment.sampling.gaussian_plant: the plant draws of a sweep, as `aeromanip sweep` makes them."""

from dataclasses import replace

import numpy as np
import pytest

from aeromanip.errors import ArgumentError
from aeromanip.experiment import PlantSpec, WindSpec, build, load_scenario, shipped_scenario
from aeromanip.experiment.sampling import gaussian_plant


@pytest.fixture(scope="module")
def experiment():
    sc = load_scenario(shipped_scenario("reach"))
    return build(replace(sc, duration=0.5, plant=PlantSpec(mass_scale={"base": 1.2}, wind=WindSpec(force=(1.0, 0.0, 0.0)))))


def test_draws_spread_around_the_plant_values(experiment):
    runs = 4000
    plant = gaussian_plant(experiment, runs, np.random.default_rng(0), mass_sigma=0.1, com_shift_sigma=0.01, wind_sigma=0.5)
    assert set(plant) == {"mass_scale", "com_shift", "wind"}  # no inertia_sigma: not drawn
    links = list(experiment.plant_description.bodies)
    mass = plant["mass_scale"]
    assert mass.shape == (runs, len(links))
    base = links.index("base")
    for j, own in enumerate(1.2 if k == "base" else 1.0 for k in links):
        assert abs(mass[:, j].mean() - own) < 3 * 0.1 * own / np.sqrt(runs)
        assert abs(mass[:, j].std() / (0.1 * own) - 1) < 0.05
    shift = plant["com_shift"]["base"]
    assert shift.shape == (runs, 3) and np.all(np.abs(shift.mean(0)) < 3 * 0.01 / np.sqrt(runs))
    np.testing.assert_allclose(plant["wind"].mean(0), [1.0, 0.0, 0.0], atol=3 * 0.5 / np.sqrt(runs))
    assert mass[:, base].min() > 0


def test_a_seed_gives_the_same_draws_and_nothing_drawn_is_empty(experiment):
    a = gaussian_plant(experiment, 5, np.random.default_rng(3), inertia_sigma=0.05)
    b = gaussian_plant(experiment, 5, np.random.default_rng(3), inertia_sigma=0.05)
    np.testing.assert_array_equal(a["inertia_scale"], b["inertia_scale"])
    assert gaussian_plant(experiment, 5, np.random.default_rng(3)) == {}


def test_a_non_positive_factor_names_the_sigma_run_and_link(experiment):
    with pytest.raises(ArgumentError, match=r"^mass_sigma: 5 draws a non-positive factor \(run \d+, link '\w+'\); it is a "
                                            r"relative standard deviation: use a smaller one"):
        gaussian_plant(experiment, 50, np.random.default_rng(0), mass_sigma=5.0)
