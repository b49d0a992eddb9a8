"""The tilted hexarotor layout of the rotor tests (shared by tests/rotors/test_tilted.py and
test_allocation.py): its constants and :func:`tilted`."""

import numpy as np

from aeromanip.rotors import Rotor, RotorLayout

KT, KM, L, TILT = 1.2e-5, 1.5e-7, 0.25, np.radians(20.0)


def tilted(k=6):
    """k rotors at L on 2 pi/k steps, each tilted about its arm by +-TILT alternately, spins alternating."""
    rotors = []
    for i in range(k):
        phi, alpha = 2 * np.pi * i / k, TILT * (-1) ** i
        tangential = np.array([-np.sin(phi), np.cos(phi), 0.0])
        axis = np.cos(alpha) * np.array([0.0, 0.0, 1.0]) - np.sin(alpha) * tangential
        rotors.append(Rotor(L * np.array([np.cos(phi), np.sin(phi), 0.0]), axis, -(-1) ** i, KT, KM, 100.0, 1000.0))
    return RotorLayout(tuple(rotors))
