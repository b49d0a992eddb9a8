"""Shared fixtures: models are built once per session (building their CasADi functions costs time)."""

import os
from functools import cache
from pathlib import Path

# Closed-loop tests run on CasADi's virtual machine (the same functions, no compile per scenario);
# tests/test_compiled.py checks the generated C against it and exercises the cache.
os.environ.setdefault("AEROMANIP_COMPILE", "0")

import pytest
from hypothesis import settings

from dense_ref import ZOO_ROBOTS, zoo_model

from aeromanip.model import load_urdf
from aeromanip.model.presets import hexrotor_arm, quadrotor_arm

# no deadline per example: the properties are about values, and time on a shared machine is not one
settings.register_profile("aeromanip", deadline=None)
settings.load_profile("aeromanip")

DATA = Path(__file__).parent / "data"
TEST_URDFS = {
    "branching": DATA / "branching.urdf",
    "chain4": DATA / "chain4.urdf",
    "shipped_patterns": DATA / "shipped_patterns.urdf",
}


@cache
def get_model(name: str):
    """A model by name: the presets and the test URDFs, each built once."""
    if name == "hexrotor":
        return hexrotor_arm()
    if name == "quadrotor":
        return quadrotor_arm()
    return load_urdf(TEST_URDFS[name])


@pytest.fixture(scope="session")
def hexrotor():
    return get_model("hexrotor")


@pytest.fixture(scope="session")
def quadrotor():
    return get_model("quadrotor")


@pytest.fixture(scope="session", params=sorted(TEST_URDFS))
def test_urdf(request):
    """(path, model) for each of the test URDFs."""
    return TEST_URDFS[request.param], get_model(request.param)


@pytest.fixture(scope="session", params=["hexrotor", "quadrotor", *sorted(TEST_URDFS)])
def any_model(request):
    """Every model: presets and test URDFs."""
    return get_model(request.param)


@pytest.fixture(scope="session", params=["hexrotor", "quadrotor", *sorted(TEST_URDFS), *sorted(ZOO_ROBOTS)])
def every_model(request):
    """Every model: presets, test URDFs and the zoo's descriptions (tests/data/zoo)."""
    return zoo_model(request.param) if request.param in ZOO_ROBOTS else get_model(request.param)
