"""Helpers for closed-loop tests: scenarios written to a temporary folder, Lyapunov checks."""

import numpy as np
import pytest

from aeromanip.scenario import load_scenario, simulate

EXAMPLE = """
duration = {duration}
dt = 0.001
[model]
{model}
[controller]
kind = "{kind}"
{retraction}
[reference]
com_times = [0.0, 2.0, 4.0]
com_points = [[0,0,0], [0.5,0.2,0.3], [1.0,0.5,0.3]]
yaw_times = [0.0, 4.0]
yaw_values = [0.0, 0.5]
joint_times = [0.0, 4.0]
joint_values = [{joints0}, {joints1}]
[initial]
com_offset = [0.2, -0.1, 0.1]
rpy_offset = [0.2, 0.1, 0.0]
joint_offset = {joint_offset}
"""


@pytest.fixture
def write_scenario(tmp_path):
    counter = iter(range(1000))

    def write(text: str):
        path = tmp_path / f"scenario{next(counter)}.toml"
        path.write_text(text)
        return path

    return write


def example_text(kind="geometric", retraction="cay", model='preset = "hexrotor-arm"', n=2, duration=4.0):
    j0 = [0.0] * n
    j1 = [0.5, -0.3, 0.4, -0.2][:n]
    off = [0.1, -0.1, 0.05, -0.05][:n]
    return EXAMPLE.format(
        duration=duration,
        model=model,
        kind=kind,
        retraction=f'retraction = "{retraction}"' if kind == "geometric" else "",
        joints0=j0,
        joints1=j1,
        joint_offset=off,
    )


def lyapunov_rate_error(result):
    """Pointwise |dV/dt (central differences) - Vdot_design| relative to |Vdot_design|, interior samples."""
    t, V, Vd = result.data["t"], result.data["V"], result.data["Vdot_design"]
    dV = (V[2:] - V[:-2]) / (t[2:] - t[:-2])
    ref = Vd[1:-1]
    floor = 1e-9 * np.abs(Vd).max()
    return np.abs(dV - ref) / (np.abs(ref) + floor)


def run_text(write_scenario, text):
    return simulate(load_scenario(write_scenario(text)))
