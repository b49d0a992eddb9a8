"""Rotor layouts: rotor geometry and constants, and the map from squared speeds to (u, tau_R) (eq. 1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class LayoutError(ValueError):
    """A rotor layout is invalid; the message names the rotor or the missing axis."""


@dataclass(frozen=True)
class Rotor:
    """One rotor: position (m, base frame), thrust axis (unit, base frame), spin (+1 counter-clockwise
    about the axis, -1 clockwise), thrust constant kt (N/(rad/s)^2), drag-torque constant km
    (N m/(rad/s)^2), speed limits (rad/s) and propeller radius (m, for drawing and clearance)."""

    position: np.ndarray
    axis: np.ndarray
    spin: int
    kt: float
    km: float
    min_speed: float
    max_speed: float
    radius: float = 0.0


@dataclass(frozen=True)
class RotorLayout:
    """A set of rotors fixed to the base."""

    rotors: tuple[Rotor, ...]
    name: str = "custom"

    def __post_init__(self):
        if not self.rotors:
            raise LayoutError("a rotor layout needs at least one rotor")
        for i, r in enumerate(self.rotors, 1):
            if not r.min_speed <= r.max_speed:
                raise LayoutError(f"rotor {i}: min_speed {r.min_speed} > max_speed {r.max_speed}")
            if r.min_speed < 0 or r.kt <= 0 or r.km < 0:
                raise LayoutError(f"rotor {i}: needs kt > 0, km >= 0 and min_speed >= 0")
            if abs(np.linalg.norm(r.axis) - 1) > 1e-9:
                raise LayoutError(f"rotor {i}: thrust axis {np.asarray(r.axis).tolist()} is not a unit vector")
            if r.spin not in (1, -1):
                raise LayoutError(f"rotor {i}: spin must be +1 or -1, got {r.spin}")
        P = np.array([r.position for r in self.rotors])
        for i in range(len(P)):
            for j in range(i + 1, len(P)):
                if np.linalg.norm(P[i] - P[j]) < 1e-6:
                    raise LayoutError(f"rotors {i + 1} and {j + 1} are coincident at {P[i].tolist()} m")
        A = self.allocation_matrix()
        for row, axis in ((1, "roll (x)"), (2, "pitch (y)"), (3, "yaw (z)")):
            if np.linalg.matrix_rank(A[[0, row]]) < 2:
                raise LayoutError(f"the layout cannot produce {axis} torque independently of lift")
        if np.linalg.matrix_rank(A) < 4:
            raise LayoutError("the layout cannot produce lift, roll, pitch and yaw torque independently")

    def allocation_matrix(self) -> np.ndarray:
        """4 x k matrix: rows (u, tau_x, tau_y, tau_z), columns rotors, acting on squared speeds.

        Rotor i contributes thrust ``kt a_i`` at ``p_i`` and drag torque ``-spin_i km a_i``; ``u`` is the
        base-z component of the total thrust.
        """
        cols = []
        for r in self.rotors:
            f = r.kt * np.asarray(r.axis, float)
            tau = np.cross(r.position, f) - r.spin * r.km * np.asarray(r.axis, float)
            cols.append(np.r_[f[2], tau])
        return np.array(cols).T

    def outer_extent(self, direction) -> float:
        """How far the propeller discs reach along a unit direction in the base x-y plane, m."""
        d = np.asarray(direction, float)
        return max(float(np.dot(r.position[:2], d[:2])) + r.radius for r in self.rotors)

    @classmethod
    def preset(cls, name: str, arm_length: float, kt: float, km: float, min_speed: float, max_speed: float,
               radius: float = 0.0, coaxial_gap: float = 0.06) -> "RotorLayout":
        """``quad-plus`` (numbered and signed as in (1)), ``quad-x``, ``hex`` (flat, six arms) or ``y6``
        (three spokes at 120 degrees, at -60, 60 and 180 degrees from base x, a coaxial
        counter-rotating pair on each, ``coaxial_gap`` apart)."""
        def rotor(angle, spin, z=0.0):
            p = np.array([arm_length * np.cos(angle), arm_length * np.sin(angle), z])
            return Rotor(p, np.array([0.0, 0.0, 1.0]), spin, kt, km, min_speed, max_speed, radius)

        if name == "quad-plus":  # (1): rotor 1 at +x, 2 at -y, 3 at -x, 4 at +y; 1, 3 give +km yaw torque
            rotors = [rotor(a, s) for a, s in ((0.0, -1), (-np.pi / 2, 1), (np.pi, -1), (np.pi / 2, 1))]
        elif name == "quad-x":
            rotors = [rotor(a, s) for a, s in ((np.pi / 4, -1), (-np.pi / 4, 1), (-3 * np.pi / 4, -1), (3 * np.pi / 4, 1))]
        elif name == "hex":
            rotors = [rotor(k * np.pi / 3, 1 if k % 2 else -1) for k in range(6)]
        elif name == "y6":
            rotors = []
            for a in (-np.pi / 3, np.pi / 3, np.pi):
                rotors += [rotor(a, -1, coaxial_gap / 2), rotor(a, 1, -coaxial_gap / 2)]
        else:
            raise LayoutError(f"unknown layout preset {name!r} (known: quad-plus, quad-x, hex, y6)")
        return cls(tuple(rotors), name)


# Hexrotor preset (paper §5: Y6, three spokes at 120 degrees): 0.275 m spokes and 10-inch
# (0.127 m radius) propellers, kt and km typical of 10-inch propellers on 4S motors
# (hover at about 510 rad/s for the 1.9 kg vehicle).
HEXROTOR_Y6 = dict(name="y6", arm_length=0.275, kt=1.2e-5, km=1.5e-7, min_speed=100.0, max_speed=1000.0, radius=0.127)
