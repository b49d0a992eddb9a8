"""The multi-body model: CasADi functions of the free-flying tree (paper §2, §4, eq. 27).

Rigid-body algorithms come from adam-robotics (CasADi backend, body-fixed representation), which
matches Pinocchio to round-off; this module fixes the project's conventions on top of it:

* base twist ``xi = (omega0, v0, r_dot)``: base angular velocity and velocity of the base frame
  origin, both in base-frame coordinates, then joint rates (adam orders ``(v0, omega0, r_dot)``);
* gravity ``-g`` along world z (g = 9.81 m/s^2 unless given);
* inputs: lift ``u`` along base z acting at the base frame origin, base torque ``tau_R`` (base
  frame) and joint torques ``tau_r``.

Each quantity is a ``casadi.Function``; calling one on SX arguments inlines its expression, so the
controllers and the plant differentiate and generate code through them.
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np
from adam.casadi import KinDynComputations
from adam.core.constants import Representations

from aeromanip.model import aba
from aeromanip.model.description import ModelDescription, ModelError

GRAVITY = 9.81  # m/s^2, along -z of the world frame


def _as_np(value):
    a = np.array(value, dtype=float)
    return a.ravel() if a.ndim == 2 and 1 in a.shape else a


class Model:
    """A free-flying tree of rigid bodies with a lift-and-torque-actuated base.

    Build one with :func:`aeromanip.load_urdf` or a preset. Numeric methods accept lists or numpy
    arrays and return numpy arrays; the ``f_*`` attributes are the underlying CasADi functions.
    """

    def __init__(self, description: ModelDescription, gravity: float = GRAVITY):
        self.description = description
        self.gravity = float(gravity)
        self.joint_names: list[str] = [j.name for j in description.moving_joints]
        self.n = len(self.joint_names)
        self.nv = 6 + self.n
        self.frame_names: list[str] = list(description.bodies)
        self.total_mass = description.total_mass
        #: RotorLayout of the base, or None (presets carry one; see aeromanip.rotors)
        self.rotors = None
        self._kd = KinDynComputations(
            description.urdf_text,
            self.joint_names,
            gravity=np.array([0.0, 0.0, -self.gravity, 0.0, 0.0, 0.0]),
            f_opts={},
        )
        self._kd.set_frame_velocity_representation(Representations.BODY_FIXED_REPRESENTATION)
        self._build()
        self._check_mass_matrix()

    # adam orders the base twist (v0, omega0); ours is (omega0, v0). The permutation is an involution.
    def _perm(self):
        return [3, 4, 5, 0, 1, 2] + list(range(6, self.nv))

    def _build(self) -> None:
        n, idx = self.n, self._perm()
        r = ca.SX.sym("r", n)
        R = ca.SX.sym("R", 3, 3)
        xi = ca.SX.sym("xi", self.nv)
        I4 = ca.SX.eye(4)
        H = ca.vertcat(ca.horzcat(R, ca.SX.zeros(3, 1)), ca.horzcat(ca.SX.zeros(1, 3), 1))
        kd = self._kd
        Ms = kd.mass_matrix_fun()(I4, r)[idx, idx]
        xi_adam = xi[idx]
        cor = kd.coriolis_term_fun()(I4, r, xi_adam[:6], xi_adam[6:])[idx]
        grav = kd.gravity_term_fun()(H, r)[idx]
        #: M_s(r) of (27): (6+n)x(6+n) mass matrix in the xi order.
        self.f_mass_matrix = ca.Function("mass_matrix", [r], [Ms], ["r"], ["Ms"])
        #: Coriolis and centrifugal generalized forces C_s(r, xi) xi.
        self.f_coriolis = ca.Function("coriolis", [r, xi], [cor], ["r", "xi"], ["c"])
        #: Generalized gravity forces of the base attitude R and shape r.
        self.f_gravity = ca.Function("gravity", [R, r], [grav], ["R", "r"], ["g"])
        #: Kinetic energy 1/2 xi^T M_s(r) xi, J.
        self.f_kinetic_energy = ca.Function("kinetic_energy", [r, xi], [0.5 * ca.bilin(Ms, xi, xi)], ["r", "xi"], ["T"])
        #: System centre of mass (5) in base-frame coordinates, m.
        self.f_com = ca.Function("com", [r], [kd.CoM_position_fun()(I4, r)], ["r"], ["c"])

        u = ca.SX.sym("u")
        tau = ca.SX.sym("tau", 3 + n)
        # articulated-body algorithm, O(n); lift along base z at the base origin, torque tau_R
        wrench = ca.vertcat(tau[:3], 0, 0, u)
        xidot = aba.forward_dynamics(self.description, self.joint_names, R, r, xi, wrench, tau[3:], self.gravity)
        #: Forward dynamics in the original coordinates: d xi/dt of (R, r, xi, u, tau).
        self.f_forward_dynamics = ca.Function(
            "forward_dynamics", [R, r, xi, u, tau], [xidot], ["R", "r", "xi", "u", "tau"], ["xidot"]
        )

    def _check_mass_matrix(self) -> None:
        Ms = self.mass_matrix(np.zeros(self.n))
        eig = np.linalg.eigvalsh(Ms)
        if not eig[0] > 1e-12 * eig[-1]:
            raise ModelError(f"{self.description.source}: the mass matrix is singular at r = 0 (eigenvalues {eig})")

    @cached_property
    def _frame_fns(self) -> dict[str, ca.Function]:
        r = ca.SX.sym("r", self.n)
        return {
            name: ca.Function(f"pose_{name}", [r], [self._kd.forward_kinematics_fun(name)(ca.SX.eye(4), r)], ["r"], ["T"])
            for name in self.frame_names
        }

    def f_frame_pose(self, name: str) -> ca.Function:
        """CasADi function r -> 4x4 pose of frame ``name`` in the base frame."""
        try:
            return self._frame_fns[name]
        except KeyError:
            raise KeyError(f"unknown frame '{name}'; frames: {', '.join(self.frame_names)}") from None

    # --- numeric API ---------------------------------------------------------------------------

    def _r(self, r) -> np.ndarray:
        r = np.asarray(r, float).ravel()
        if r.shape != (self.n,):
            raise ValueError(f"r must have {self.n} entries ({', '.join(self.joint_names)}), got {r.size}")
        if not np.all(np.isfinite(r)):
            raise ValueError(f"r must be finite, got {r.tolist()}")
        return r

    def _vec(self, name: str, value, size: int) -> np.ndarray:
        v = np.asarray(value, float).ravel()
        if v.shape != (size,):
            raise ValueError(f"{name} must have {size} entries, got {v.size}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} must be finite, got {v.tolist()}")
        return v

    def mass_matrix(self, r) -> np.ndarray:
        """M_s(r) of (27), (6+n)x(6+n), in the order xi = (omega0, v0, r_dot); kg, kg m, kg m^2."""
        return _as_np(self.f_mass_matrix(self._r(r)))

    def com(self, r) -> np.ndarray:
        """System centre of mass (5) in the base frame, m."""
        return _as_np(self.f_com(self._r(r)))

    def kinetic_energy(self, r, xi) -> float:
        """Kinetic energy 1/2 xi^T M_s(r) xi, J."""
        return float(self.f_kinetic_energy(self._r(r), self._vec("xi", xi, self.nv)))

    def frame_pose(self, name: str, r) -> np.ndarray:
        """4x4 pose of frame (link) ``name`` in the base frame."""
        return _as_np(self.f_frame_pose(name)(self._r(r)))

    def forward_dynamics(self, R, r, xi, u, tau) -> np.ndarray:
        """d xi/dt for base attitude R (3x3), shape r, twist xi, lift u (N), tau = (tau_R, tau_r)."""
        R = np.asarray(R, float)
        if R.shape != (3, 3) or not np.all(np.isfinite(R)) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
            raise ValueError(f"R must be a 3x3 rotation matrix, got {R.tolist()}")
        return _as_np(
            self.f_forward_dynamics(R, self._r(r), self._vec("xi", xi, self.nv), self._vec("u", u, 1)[0], self._vec("tau", tau, 3 + self.n))
        )

    def __repr__(self) -> str:
        return (
            f"Model({self.description.name!r}, base={self.description.base!r}, joints={self.joint_names}, "
            f"mass={self.total_mass:.4g} kg)"
        )
