"""Rotors known only by thrust: the per-unit-thrust contract, and allocation on thrusts."""

import numpy as np
import pytest

from aeromanip.rotors import LayoutError, Rotor, RotorLayout

KT, KM = 1.2e-5, 1.5e-7


def speed_layout():
    return RotorLayout.preset("hex", arm_length=0.3, kt=KT, km=KM, min_speed=100.0, max_speed=1000.0)


def as_thrust(layout):
    return RotorLayout(tuple(Rotor.from_thrust(r.position, r.axis, r.torque_per_thrust, r.min_thrust, r.max_thrust)
                             for r in layout.rotors))


def test_speed_rotor_contract_per_unit_thrust():
    r = speed_layout().rotors[0]
    assert r.min_thrust == pytest.approx(KT * 100.0**2)
    assert r.max_thrust == pytest.approx(KT * 1000.0**2)
    assert r.torque_per_thrust == pytest.approx(-r.spin * KM / KT)


def test_from_thrust_spin_follows_the_drag_torque_sign():
    z = np.array([0.0, 0.0, 1.0])
    assert Rotor.from_thrust(np.zeros(3), z, 0.02, 0.0, 10.0).spin == -1
    assert Rotor.from_thrust(np.zeros(3), z, -0.02, 0.0, 10.0).spin == 1
    assert Rotor.from_thrust(np.zeros(3), z, 0.0, 0.0, 10.0).spin == 1
    r = Rotor.from_thrust([0.1, 0.0, 0.0], z, -0.02, 1.0, 10.0, radius=0.1)
    assert (r.kt, r.min_speed, r.min_thrust, r.max_thrust, r.torque_per_thrust) == (None, None, 1.0, 10.0, -0.02)


def test_thrust_layout_produces_the_same_wrench_for_the_same_thrusts():
    speed = speed_layout()
    thrust = as_thrust(speed)
    f = np.random.default_rng(0).uniform(1.0, 10.0, 6)
    np.testing.assert_allclose(thrust.allocation_matrix() @ f, speed.allocation_matrix() @ (f / KT), rtol=1e-12, atol=1e-15)
    lo, hi = thrust.bounds
    np.testing.assert_allclose(lo, KT * 100.0**2)
    np.testing.assert_allclose(hi, KT * 1000.0**2)


def test_thrust_allocation_returns_the_thrusts_of_the_speed_allocation():
    speed = speed_layout()
    thrust = as_thrust(speed)
    requests = [(40.0, [0.3, -0.2, 0.05]), (40.0, [0.0, 0.0, 5.0]), (200.0, [3.0, 1.0, 0.0])]
    for u, tau in requests:
        a, b = speed.allocate(u, tau), thrust.allocate(u, tau)
        assert b.speeds is None  # thrust rotors report thrusts only
        np.testing.assert_allclose(b.thrusts, KT * a.speeds**2, rtol=1e-9)
        np.testing.assert_allclose(b.tau, a.tau, atol=1e-9)
        assert b.saturated == a.saturated


def test_bad_thrust_rotors_are_named():
    z = np.array([0.0, 0.0, 1.0])
    rotors = [Rotor.from_thrust([np.cos(a), np.sin(a), 0.0], z, 0.01 * (-1) ** k, 0.0, 10.0)
              for k, a in enumerate(np.arange(4) * np.pi / 2)]
    with pytest.raises(LayoutError, match="rotor 2: needs finite thrust limits"):
        RotorLayout((rotors[0], Rotor.from_thrust([0, 1, 0], z, 0.01, 5.0, 5.0), *rotors[2:]))
    with pytest.raises(LayoutError, match="cannot mix"):
        RotorLayout((*rotors[:3], speed_layout().rotors[0]))
