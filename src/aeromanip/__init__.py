"""aeromanip: trajectory control of multirotor aerial manipulators."""

__version__ = "0.1.0"

from aeromanip.model import GRAVITY, Model, ModelError, load_mjcf, load_model, load_urdf
from aeromanip.model import presets
from aeromanip.scenario import Scenario, ScenarioError, load_scenario, simulate
from aeromanip.sim.closed_loop import SimulationError
from aeromanip.sim.result import Result
from aeromanip.sweep import SweepResult, sweep

__all__ = [
    "GRAVITY",
    "Model",
    "ModelError",
    "Result",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "load_mjcf",
    "load_model",
    "load_scenario",
    "load_urdf",
    "presets",
    "simulate",
    "sweep",
    "SweepResult",
]
