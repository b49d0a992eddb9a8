"""The multi-body model: CasADi functions of the free-flying tree (paper §2, §4, eq. 27).

The rigid-body algorithms (:mod:`aeromanip.model.rbd`) run on the description's lumped tree;
this module fixes the project's conventions on top of them:

* base twist ``xi = (omega0, v0, r_dot)``: base angular velocity and velocity of the base frame
  origin, both in base-frame coordinates, then joint rates;
* gravity ``-g`` along world z (g = 9.81 m/s^2 unless given);
* inputs: lift ``u`` along base z acting at the base frame origin, base torque ``tau_R`` (base
  frame) and joint torques ``tau_r``; or, for the plant, any base wrench.

Each quantity is a ``casadi.Function``; calling one on SX arguments inlines its expression, so the
controllers and the plant differentiate and generate code through them.
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from aeromanip.errors import ArgumentError, UnknownName, numbers
from aeromanip.model import rbd
from aeromanip.model.description import ModelDescription, ModelError, values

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
        self.joints = description.tree.joints
        self.joint_names: list[str] = [j.name for j in self.joints]
        self.n = len(self.joint_names)
        self.nv = 6 + self.n
        self.frame_names: list[str] = list(description.bodies)
        self.total_mass = description.total_mass
        #: RotorLayout of the base, or None (presets carry one; see aeromanip.rotors)
        self.rotors = None
        #: One-line remarks on what the loader read otherwise than written or left out of the file
        self.notes: list[str] = list(description.notes)
        self._build()
        self._check_mass_matrix()

    def _build(self) -> None:
        n, tree = self.n, self.description.tree
        r = ca.SX.sym("r", n)
        R = ca.SX.sym("R", 3, 3)
        xi = ca.SX.sym("xi", self.nv)
        Ms = rbd.mass_matrix(tree, r)
        #: M_s(r) of (27): (6+n)x(6+n) mass matrix in the xi order.
        self.f_mass_matrix = ca.Function("mass_matrix", [r], [Ms], ["r"], ["Ms"])
        #: Kinetic energy 1/2 xi^T M_s(r) xi, J.
        self.f_kinetic_energy = ca.Function("kinetic_energy", [r, xi], [0.5 * ca.bilin(Ms, xi, xi)], ["r", "xi"], ["T"])
        #: System centre of mass (5) in base-frame coordinates, m.
        self.f_com = ca.Function("com", [r], [rbd.center_of_mass(tree, r)], ["r"], ["c"])

        wrench, tau_r = ca.SX.sym("wrench", 6), ca.SX.sym("tau_r", n)
        xidot = rbd.forward_dynamics(tree, R, r, xi, wrench, tau_r, self.gravity)
        #: Forward dynamics under any base wrench (torque, force; base frame, at the base origin).
        self.f_forward_dynamics_wrench = ca.Function(
            "forward_dynamics_wrench", [R, r, xi, wrench, tau_r], [xidot], ["R", "r", "xi", "wrench", "tau_r"], ["xidot"]
        )
        u, tau = ca.SX.sym("u"), ca.SX.sym("tau", 3 + n)
        lift = self.f_forward_dynamics_wrench(R, r, xi, ca.vertcat(tau[:3], 0, 0, u), tau[3:])
        #: Forward dynamics in the original coordinates: d xi/dt of (R, r, xi, u, tau).
        self.f_forward_dynamics = ca.Function(
            "forward_dynamics", [R, r, xi, u, tau], [lift], ["R", "r", "xi", "u", "tau"], ["xidot"]
        )

    def _check_mass_matrix(self) -> None:
        """M_s(0) must be positive definite; otherwise name the joint (or the base) that moves nothing."""
        Ms = self.mass_matrix(np.zeros(self.n))
        eig, vec = np.linalg.eigh(Ms)
        if eig[0] > 1e-12 * eig[-1]:
            return
        src, k = self.description.source, int(np.argmax(np.abs(vec[:, 0])))
        if k >= 6:
            j = self.joints[k - 6]
            raise ModelError(
                f"{src}: joint '{j.name}': the mass matrix is singular at r = 0: link '{j.child}' and the links "
                f"it carries have no mass or inertia that the joint moves (a point mass on its axis?)"
            )
        raise ModelError(
            f"{src}: the mass matrix is singular at r = 0 (eigenvalues {values(eig)}): "
            "the base and what is fixed to it have no inertia about some axis"
        )

    @cached_property
    def _frame_fns(self) -> dict[str, ca.Function]:
        r, tree = ca.SX.sym("r", self.n), self.description.tree
        # indices, not names, in the function names: link names need not be valid C identifiers
        return {
            name: ca.Function(f"frame_pose_{i}", [r], [rbd.frame_pose(tree, name, r)], ["r"], ["T"])
            for i, name in enumerate(self.frame_names)
        }

    @cached_property
    def f_inverse_dynamics(self) -> ca.Function:
        """CasADi function (R, r, xi, xidot) -> (wrench, tau_r): the base wrench (torque N m, force N;
        base frame, at the base origin) and joint torques for which the forward dynamics give xidot
        (the RNEA, O(n))."""
        r, R = ca.SX.sym("r", self.n), ca.SX.sym("R", 3, 3)
        xi, xidot = ca.SX.sym("xi", self.nv), ca.SX.sym("xidot", self.nv)
        gen = rbd.inverse_dynamics(self.description.tree, R, r, xi, xidot, self.gravity)
        return ca.Function("inverse_dynamics", [R, r, xi, xidot], [gen[:6], gen[6:]], ["R", "r", "xi", "xidot"],
                           ["wrench", "tau_r"])

    @cached_property
    def inertial_parameters(self) -> np.ndarray:
        """The bodies' inertial parameters (10 per body of the lumped tree, body after body; see
        :func:`aeromanip.model.rbd.inertial_parameters`): what the ``f_*_params`` functions take."""
        return rbd.inertial_parameters(self.description.tree)

    @cached_property
    def f_forward_dynamics_params(self) -> ca.Function:
        """As ``f_forward_dynamics_wrench`` with the bodies' inertial parameters an input ``params``
        (:attr:`inertial_parameters`): one function for every variant of the bodies on this tree."""
        R, r, xi = ca.SX.sym("R", 3, 3), ca.SX.sym("r", self.n), ca.SX.sym("xi", self.nv)
        wrench, tau_r, params = ca.SX.sym("wrench", 6), ca.SX.sym("tau_r", self.n), ca.SX.sym("params", self.inertial_parameters.size)
        xidot = rbd.forward_dynamics(self.description.tree, R, r, xi, wrench, tau_r, self.gravity, params)
        return ca.Function("forward_dynamics_params", [R, r, xi, wrench, tau_r, params], [xidot],
                           ["R", "r", "xi", "wrench", "tau_r", "params"], ["xidot"])

    @cached_property
    def f_mass_matrix_params(self) -> ca.Function:
        """CasADi function (r, params) -> M_s(r) of the bodies with inertial parameters ``params``."""
        r, params = ca.SX.sym("r", self.n), ca.SX.sym("params", self.inertial_parameters.size)
        return ca.Function("mass_matrix_params", [r, params], [rbd.mass_matrix(self.description.tree, r, params)],
                           ["r", "params"], ["Ms"])

    @cached_property
    def f_com_params(self) -> ca.Function:
        """CasADi function (r, params) -> the system CoM (base frame, m) of the bodies with inertial
        parameters ``params``."""
        r, params = ca.SX.sym("r", self.n), ca.SX.sym("params", self.inertial_parameters.size)
        return ca.Function("com_params", [r, params], [rbd.center_of_mass(self.description.tree, r, params)],
                           ["r", "params"], ["c"])

    def f_frame_pose(self, name: str) -> ca.Function:
        """CasADi function r -> 4x4 pose of frame ``name`` in the base frame."""
        try:
            return self._frame_fns[name]
        except KeyError:
            raise UnknownName(f"unknown frame '{name}'; frames: {', '.join(self.frame_names)}") from None

    def joints_moving(self, name: str, axis=(0.0, 0.0, 1.0)) -> list[str]:
        """Names of the joints that move frame ``name``'s origin or its direction ``axis`` (frame
        coordinates) in the base frame (:func:`aeromanip.model.rbd.joints_moving`): none for a
        frame fixed to the base or on a propeller's spin joint about that axis."""
        self.f_frame_pose(name)  # UnknownName for an unknown frame
        return [self.joint_names[k] for k in rbd.joints_moving(self.description.tree, name, axis)]

    # --- numeric API ---------------------------------------------------------------------------

    def _r(self, r) -> np.ndarray:
        return numbers(r, f"r ({', '.join(self.joint_names)})", self.n).ravel()

    def _vec(self, name: str, value, size: int) -> np.ndarray:
        return numbers(value, name, size).ravel()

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
        R = numbers(R, "R")
        if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
            raise ArgumentError(f"R must be a 3x3 rotation matrix (orthonormal, determinant +1), got {R.tolist()}")
        return _as_np(
            self.f_forward_dynamics(R, self._r(r), self._vec("xi", xi, self.nv), self._vec("u", u, 1)[0], self._vec("tau", tau, 3 + self.n))
        )

    def __repr__(self) -> str:
        return (
            f"Model({self.description.name!r}, base={self.description.base!r}, joints={self.joint_names}, "
            f"mass={self.total_mass:.4g} kg)"
        )
