"""Closed-loop tracking with both controllers: convergence, V decreasing, dV/dt = Vdot_design."""

import numpy as np
import pytest

from conftest import example_text, lyapunov_rate_error, run_text

BRANCHING = 'urdf = "{}"'


@pytest.mark.parametrize("kind", ["geometric", "euler"])
@pytest.mark.parametrize("model", ["hexrotor", "branching"])
def test_tracks_min_snap_path_with_joint_motion(write_scenario, kind, model):
    from pathlib import Path

    if model == "hexrotor":
        text = example_text(kind)
    else:
        urdf = Path(__file__).parents[1] / "data" / "branching.urdf"
        text = example_text(kind, model=BRANCHING.format(urdf), n=4)
    res = run_text(write_scenario, text)
    s = res.summary
    assert s["final_com_error_m"] < 1e-4
    assert s["final_joint_error_rad"] < 1e-4
    V = res.data["V"]
    assert np.all(np.diff(V) <= 1e-12 * V[0]), "V rose"
    assert lyapunov_rate_error(res).max() < 1e-3


def test_printed_sign_of_45_breaks_the_lyapunov_identity(hexrotor):
    """docs/ERRATA.md §7: with the printed cross term rho^T (a x c) dV/dt departs from Vdot_design."""
    from aeromanip.control import Reference, make_controller
    from aeromanip.reference import Hold, MinSnap
    from aeromanip.sim.closed_loop import run
    from aeromanip.sim.plant import StateLayout
    from aeromanip.sim.result import Result

    ref = Reference(MinSnap([0, 2], [[0, 0, 0], [0.5, 0.2, 0.3]]), Hold([0.0]), Hold([0.0, 0.0]))
    L = StateLayout(hexrotor.n)
    x0 = L.join([0.2, -0.1, 0.1], np.eye(3), [0.1, -0.1], np.zeros(hexrotor.nv))
    errors = {}
    for sign in (1.0, -1.0):
        c = make_controller(hexrotor, ref, "geometric", "cay", cross_sign=sign)
        res = Result.from_trajectory(run(c, x0, 0.3, 1e-3), hexrotor.joints, 0.0)
        errors[sign] = lyapunov_rate_error(res).max()
    assert errors[1.0] < 1e-3
    assert errors[-1.0] > 0.1
