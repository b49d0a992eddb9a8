"""Experiment.reference_at: the reference the law tracks at a time, and its derivatives."""

from pathlib import Path

import numpy as np
import pytest

import aeromanip
from aeromanip.errors import ArgumentError


@pytest.fixture(scope="module")
def track():
    return aeromanip.build(aeromanip.load_scenario(Path(__file__).parents[2] / "examples" / "track.toml"))


def test_waypoints_are_met_at_their_times(track):
    # examples/track.toml: com_points at 0, 2, 4 s; yaw 0 -> 0.5 and joints 0 -> (0.5, -0.3) over 4 s
    for t, com in [(0.0, [0, 0, 0]), (2.0, [0.5, 0.2, 0.3]), (4.0, [1.0, 0.5, 0.3])]:
        at = track.reference_at(t)
        np.testing.assert_allclose(at["com"], com, atol=1e-12)
    end = track.reference_at(4.0)
    np.testing.assert_allclose(end["yaw"], [0.5], atol=1e-12)
    np.testing.assert_allclose(end["joints"], [0.5, -0.3], atol=1e-12)
    assert set(end) == {"com", "yaw", "joints"}


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_derivatives_are_the_finite_differences_of_the_order_below(track, order):
    h, t = 1e-5, 1.3
    up, down = track.reference_at(t + h, order - 1), track.reference_at(t - h, order - 1)
    at = track.reference_at(t, order)
    assert set(at) == ({"com", "yaw", "joints"} if order <= 2 else {"com"})
    for name, value in at.items():
        np.testing.assert_allclose(value, (up[name] - down[name]) / (2 * h), rtol=1e-6, atol=1e-7)


def test_other_waypoint_values(track):
    values = track.reference.values_with(com=[[0, 0, 0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    np.testing.assert_allclose(track.reference_at(2.0, reference_values=values)["com"], [1.0, 0, 0], atol=1e-12)


@pytest.mark.parametrize("kwargs, message", [
    ({"t": "1"}, "reference_at: t must be numbers, got '1'"),
    ({"t": float("nan")}, "reference_at: t must be finite"),
    ({"t": True}, "reference_at: t must be numbers, got True"),
    ({"t": 1.0, "order": 5}, "reference_at: order must be an integer from 0 to 4, got 5"),
    ({"t": 1.0, "order": 1.0}, "reference_at: order must be an integer from 0 to 4, got 1.0"),
    ({"t": 1.0, "reference_values": [0.0]}, "reference_at: reference_values must have"),
])
def test_bad_arguments_are_named(track, kwargs, message):
    with pytest.raises(ArgumentError, match="^" + message.replace("(", r"\(").replace(")", r"\)")):
        track.reference_at(**kwargs)


def test_spec_classes_are_public():
    from aeromanip import experiment

    for name in ("ActuatorSpec", "ControllerSpec", "PayloadSpec", "PlantSpec", "RotorSpec", "SensorSpec", "WindSpec"):
        assert getattr(aeromanip, name) is getattr(experiment, name)
