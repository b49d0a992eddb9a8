"""The coordinate-based law (Prop. 1) at random states: the Lyapunov rate equals its design value."""

import numpy as np

from aeromanip.control import Reference, make_controller
from aeromanip.reference import MinSnap
from conftest import lyapunov_rate_at_states, random_states


def test_lyapunov_rate_equals_the_design_rate_at_random_states(any_model):
    """dV2/dt along the plant's flow = -1/2 z0^T Q z0 - z1^T K1 z1 - z2^T K2 z2 pointwise: Q of
    docs/ERRATA.md §6, the lift term of (7) with S in the world frame (§5) and no 1/2 on K1, K2 (§12).
    (b'' of (23), §11, is taken by AD here.)"""
    n = any_model.n
    com = MinSnap([0.0, 2.0, 4.0], [[0, 0, 0], [0.5, 0.2, 0.3], [1.0, 0.5, 0.3]])
    joints = MinSnap([0.0, 4.0], [np.zeros(n), np.linspace(0.5, -0.3, n)])
    c = make_controller(any_model, Reference(com, MinSnap([0.0, 4.0], [[0.0], [0.5]]), joints), "euler")
    rates = lyapunov_rate_at_states(c, random_states(any_model, 10, seed=4))
    assert len(rates) >= 8
    dV, design = rates.T
    assert np.all(design < 0)
    np.testing.assert_allclose(dV, design, rtol=1e-8, atol=1e-8 * np.abs(design).max())
