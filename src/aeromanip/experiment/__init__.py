"""Experiments: the frozen scenario (built in code or read from TOML) and the one builder that
turns it into the runnable pieces."""

from aeromanip.experiment.build import Experiment, build, shipped_scenario, simulate
from aeromanip.experiment.spec import (
    ActuatorSpec, ControllerSpec, InitialSpec, ModelSpec, PayloadSpec, PlantSpec, ReferenceSpec, RotorSpec, Samples,
    Scenario, ScenarioError, SensorSpec, WindSpec, Waypoints,
)
from aeromanip.experiment.toml import load_scenario, scenario_from_toml

__all__ = [
    "ActuatorSpec", "ControllerSpec", "Experiment", "InitialSpec", "ModelSpec", "PayloadSpec", "PlantSpec", "ReferenceSpec", "RotorSpec",
    "Samples", "Scenario", "ScenarioError", "SensorSpec", "WindSpec", "Waypoints", "build", "load_scenario", "scenario_from_toml", "shipped_scenario",
    "simulate",
]
