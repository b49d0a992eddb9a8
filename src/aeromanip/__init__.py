"""aeromanip: trajectory control of multirotor aerial manipulators."""

__version__ = "0.1.0"

from aeromanip.control.flight import Command, FlightController, SignalError, State
from aeromanip.model import GRAVITY, Model, ModelError, load_urdf
from aeromanip.model import presets
from aeromanip.scenario import Scenario, ScenarioError, initial_state, load_scenario, simulate
from aeromanip.sim.closed_loop import SimulationError
from aeromanip.sim.result import Result
from aeromanip.sweep import SweepResult, sweep

__all__ = [
    "Command",
    "FlightController",
    "GRAVITY",
    "Model",
    "ModelError",
    "Result",
    "Scenario",
    "ScenarioError",
    "SignalError",
    "SimulationError",
    "State",
    "initial_state",
    "load_scenario",
    "load_urdf",
    "presets",
    "simulate",
    "sweep",
    "SweepResult",
]
