"""Rotor layouts: rotor geometry and constants, the wrench the rotors produce, and the prioritized
allocation of a lift and torque request to rotor thrusts (eq. 1 for parallel axes).

A rotor is known either by speed (thrust and drag constants, speed limits: the variables are the
squared speeds) or only by thrust (thrust limits and drag torque per newton, as MuJoCo's drone
models give them: the variables are the thrusts). Per unit thrust both are the same contract:
``min_thrust``, ``max_thrust`` and ``torque_per_thrust``; the allocation works on thrusts.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from itertools import combinations, product

import casadi as ca
import numpy as np

from aeromanip.errors import ArgumentError, Error, numbers


class LayoutError(Error, ValueError):
    """A rotor layout is invalid; the message names the rotor or the missing axis."""


@dataclass(frozen=True, eq=False)
class Rotor:
    """One rotor: position (m, base frame), thrust axis (unit, base frame), spin (+1 counter-clockwise
    about the axis, -1 clockwise), thrust constant kt (N/(rad/s)^2), drag-torque constant km
    (N m/(rad/s)^2), speed limits (rad/s) and propeller radius (m, for drawing and clearance).

    A rotor known only by thrust (:meth:`from_thrust`) has ``kt``, ``km`` and the speed limits
    None; its thrust limits and drag torque per newton are stored instead.
    """

    position: np.ndarray
    axis: np.ndarray
    spin: int
    kt: float | None
    km: float | None
    min_speed: float | None
    max_speed: float | None
    radius: float = 0.0
    # set by from_thrust only: (min_thrust N, max_thrust N, torque_per_thrust N m/N)
    thrust_model: tuple[float, float, float] | None = None

    def __post_init__(self):
        """The fields as floats (position and axis arrays of 3); LayoutError naming a field that is
        not finite real numbers (strings, bools, NaN), or a spin that is not the integer 1 or -1."""
        for name in ("position", "axis"):
            object.__setattr__(self, name, _numbers(getattr(self, name), f"rotor {name}", 3).ravel())
        if isinstance(self.spin, (bool, np.bool_)) or not isinstance(self.spin, (int, np.integer)) or self.spin not in (1, -1):
            raise LayoutError(f"rotor spin must be 1 or -1 (integers), got {self.spin!r}")
        object.__setattr__(self, "spin", int(self.spin))
        if self.thrust_model is None:
            for name in ("kt", "km", "min_speed", "max_speed"):
                object.__setattr__(self, name, float(_numbers(getattr(self, name), f"rotor {name}", 1).ravel()[0]))
        else:
            model = _numbers(self.thrust_model, "rotor min_thrust, max_thrust, torque_per_thrust", 3).ravel()
            object.__setattr__(self, "thrust_model", tuple(float(v) for v in model))
        radius = float(_numbers(self.radius, "rotor radius", 1).ravel()[0])
        if radius < 0:
            raise LayoutError(f"rotor radius must be >= 0 m, got {radius:g}")
        object.__setattr__(self, "radius", radius)

    @classmethod
    def from_thrust(cls, position, axis, torque_per_thrust: float, min_thrust: float, max_thrust: float,
                    radius: float = 0.0) -> "Rotor":
        """A rotor known by thrust: limits (N) and signed drag torque about the axis per newton of
        thrust (N m/N); the spin is the sign that torque implies (-sign, +1 when zero)."""
        model = _numbers((min_thrust, max_thrust, torque_per_thrust), "rotor min_thrust, max_thrust, torque_per_thrust", 3)
        return cls(position, axis, -1 if model[2] > 0 else 1, None, None, None, None, radius, tuple(model))

    @property
    def speed_based(self) -> bool:
        """True for a rotor known by speed (kt, km, speed limits)."""
        return self.thrust_model is None

    @property
    def min_thrust(self) -> float:
        """Least thrust, N."""
        return self.kt * self.min_speed**2 if self.speed_based else self.thrust_model[0]

    @property
    def max_thrust(self) -> float:
        """Largest thrust, N."""
        return self.kt * self.max_speed**2 if self.speed_based else self.thrust_model[1]

    @property
    def torque_per_thrust(self) -> float:
        """Drag torque about the thrust axis per newton of thrust, N m/N (signed: -spin km/kt)."""
        return -self.spin * self.km / self.kt if self.speed_based else self.thrust_model[2]

    @property
    def unit(self) -> float:
        """Thrust per unit of the allocation variable: kt (N/(rad/s)^2) on squared speeds, 1 on thrusts."""
        return self.kt if self.speed_based else 1.0


@dataclass(frozen=True, eq=False)
class RotorLayout:
    """A set of rotors fixed to the base."""

    rotors: tuple[Rotor, ...]
    name: str = "custom"

    def __post_init__(self):
        if not isinstance(self.rotors, (list, tuple)):
            raise LayoutError(f"rotors: expected a tuple of aeromanip.rotors.Rotor, got {type(self.rotors).__name__}")
        for i, r in enumerate(self.rotors, 1):
            if not isinstance(r, Rotor):
                raise LayoutError(f"rotor {i}: expected an aeromanip.rotors.Rotor (Rotor(position, axis, spin, kt, km, "
                                  f"min_speed, max_speed) or Rotor.from_thrust(...)), got {type(r).__name__}")
        object.__setattr__(self, "rotors", tuple(self.rotors))
        if not isinstance(self.name, str):
            raise LayoutError(f"name: expected a string, got {self.name!r}")
        if not self.rotors:
            raise LayoutError("a rotor layout needs at least one rotor")
        if len({r.speed_based for r in self.rotors}) > 1:
            raise LayoutError("a layout cannot mix rotors known by speed with rotors known only by thrust")
        for i, r in enumerate(self.rotors, 1):
            if r.speed_based:
                if not r.min_speed <= r.max_speed:
                    raise LayoutError(f"rotor {i}: min_speed {r.min_speed} > max_speed {r.max_speed}")
                if r.min_speed < 0 or r.kt <= 0 or r.km < 0:
                    raise LayoutError(f"rotor {i}: needs kt > 0, km >= 0 and min_speed >= 0")
            elif not 0 <= r.min_thrust < r.max_thrust or not np.isfinite([r.max_thrust, r.torque_per_thrust]).all():
                raise LayoutError(f"rotor {i}: needs finite thrust limits 0 <= min_thrust < max_thrust, got "
                                  f"{r.min_thrust}..{r.max_thrust} N")
            if abs(np.linalg.norm(r.axis) - 1) > 1e-9:
                raise LayoutError(f"rotor {i}: thrust axis {np.asarray(r.axis).tolist()} is not a unit vector")
            if r.spin not in (1, -1):
                raise LayoutError(f"rotor {i}: spin must be +1 or -1, got {r.spin}")
        if not any(r.axis[2] > _TILT_TOL for r in self.rotors):
            raise LayoutError(f"no rotor's thrust axis has a component along the base's +z (rotor 1's is "
                              f"{np.asarray(self.rotors[0].axis).tolist()}): the layout cannot lift")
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
        if self.tilted:
            W = self.wrench_matrix()
            if np.linalg.matrix_rank(W) < 4 + np.linalg.matrix_rank(W[3:5]):
                raise LayoutError("the tilted rotors cannot hold the lateral force at zero while producing lift, "
                                  "roll, pitch and yaw torque independently")

    @property
    def speed_based(self) -> bool:
        """True when the rotors are known by speed (kt, km, speed limits), False when only by thrust."""
        return self.rotors[0].speed_based

    @property
    def tilted(self) -> bool:
        """True when some thrust axis has a component across base z (more than round-off)."""
        return bool(np.abs(np.array([r.axis for r in self.rotors], float)[:, :2]).max() > _TILT_TOL)

    def wrench_matrix(self) -> np.ndarray:
        """6 x k matrix from rotor thrusts (N) to the base wrench (torque N m, force N; base frame,
        at the base origin).

        Rotor i's thrust ``f_i a_i`` at ``p_i`` comes with drag torque ``torque_per_thrust_i f_i a_i``.
        """
        cols = []
        for r in self.rotors:
            a = np.asarray(r.axis, float)
            cols.append(np.r_[np.cross(r.position, a) + r.torque_per_thrust * a, a])
        return np.array(cols).T

    def allocation_matrix(self) -> np.ndarray:
        """4 x k matrix: rows (u, tau_x, tau_y, tau_z), columns rotors, acting on the rotor variables:
        squared speeds ((rad/s)^2) for speed rotors, thrusts (N) for thrust rotors.

        ``u`` is the base-z component of the total thrust (rows of :meth:`wrench_matrix`).
        """
        return self.wrench_matrix()[[5, 0, 1, 2]] * np.array([r.unit for r in self.rotors])

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the rotor variables of :meth:`allocation_matrix`: squared speeds, (rad/s)^2, or thrusts, N."""
        unit = np.array([r.unit for r in self.rotors])
        lo, hi = self.thrust_bounds
        return lo / unit, hi / unit

    @property
    def thrust_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Thrust limits of the rotors, N."""
        return np.array([r.min_thrust for r in self.rotors]), np.array([r.max_thrust for r in self.rotors])

    @cached_property
    def f_wrench(self) -> ca.Function:
        """CasADi function: rotor speeds (rad/s; thrusts, N, for thrust rotors) -> base wrench of
        :meth:`wrench_matrix` (torque N m, force N)."""
        v = ca.SX.sym("v", len(self.rotors))
        thrust = ca.DM([r.kt for r in self.rotors]) * v * v if self.speed_based else v
        return ca.Function("rotor_wrench", [v], [ca.DM(self.wrench_matrix()) @ thrust], ["v"], ["wrench"])

    @cached_property
    def f_allocate(self) -> ca.Function:
        """CasADi function (u, tau_R) -> (rotor, thrusts, wrench, stage): see :meth:`allocate`.

        ``rotor`` is the speeds (rad/s) for speed rotors, the thrusts (N) for thrust rotors;
        ``wrench`` (6) is what the thrusts produce (torque, force; base frame, at the base origin);
        ``stage`` 1 when the request is met exactly, 2-4 the priority stage that was needed.
        """
        return _allocation_function(self)

    def allocate(self, u, tau_R) -> "Allocation":
        """Rotor thrusts (N) and speeds (rad/s) for lift u (N) and base torque tau_R (N m), with zero
        lateral force; one request or arrays.

        A request that the limits allow is met exactly (thrusts as close to mid-range as possible,
        relative to each rotor's range; with tilted rotors the base-x and -y force is held at zero).
        Otherwise, in order: lift, roll/pitch torque and zero lateral force are kept and yaw torque
        is given up as little as the limits allow; if that too is impossible, roll/pitch torque is
        scaled down (same direction) as little as possible, lift first clipped to its achievable
        range; as a last resort, the clipped least-squares thrusts (lateral force then a by-product
        of that fit).
        """
        u, tau = numbers(u, "allocate: u"), numbers(tau_R, "allocate: tau_R")
        if u.size == 0:
            raise ArgumentError("allocate: u must hold at least one request, got none")
        single = u.ndim == 0
        U, T = np.atleast_1d(u), np.atleast_2d(tau)
        if T.shape[-1] != 3 or T.shape[0] != U.shape[0]:
            raise ArgumentError(f"allocate: tau_R must be 3 values per request, got shape {tau.shape} for {U.size} lifts")
        f = self.f_allocate.map(U.size)
        rotor, thrusts, wrench, stage = (np.array(v).T for v in f(U.reshape(1, -1), T.T))
        achieved = wrench[:, [5, 0, 1, 2]]
        res = Allocation(rotor if self.speed_based else None, thrusts, achieved[:, 0], achieved[:, 1:], wrench[:, 3:],
                         stage.ravel() > 1, np.c_[U, T] - achieved)
        return res.first() if single else res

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
        arm_length = float(_numbers(arm_length, "arm_length", 1).ravel()[0])
        coaxial_gap = float(_numbers(coaxial_gap, "coaxial_gap", 1).ravel()[0])
        if arm_length <= 0 or coaxial_gap < 0:
            raise LayoutError(f"arm_length must be > 0 m and coaxial_gap >= 0 m, got {arm_length:g} and {coaxial_gap:g}")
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


@dataclass(frozen=True)
class Allocation:
    """Result of :meth:`RotorLayout.allocate`: speeds (rad/s; None for thrust rotors), thrusts (N),
    achieved lift (N), torque (N m) and force (N, base frame; x and y are the lateral force),
    ``saturated`` (the request could not be met exactly) and the residual (u, tau) request - achieved."""

    speeds: np.ndarray | None
    thrusts: np.ndarray
    u: np.ndarray
    tau: np.ndarray
    force: np.ndarray
    saturated: np.ndarray
    residual: np.ndarray

    def first(self) -> "Allocation":
        return Allocation(None if self.speeds is None else self.speeds[0], self.thrusts[0], float(self.u[0]),
                          self.tau[0], self.force[0], bool(self.saturated[0]), self.residual[0])


def _numbers(value, name: str, size: int) -> np.ndarray:
    """:func:`aeromanip.errors.numbers` raising LayoutError."""
    try:
        return numbers(value, name, size)
    except ArgumentError as e:
        raise LayoutError(str(e)) from None


_FEAS_TOL = 1e-12
_TILT_TOL = 1e-9  # lateral axis components below this are round-off (axes read from rotated frames)
#: layouts of up to this many rotors are allocated exactly by enumeration; larger ones by the
#: bounded active-set method (:func:`_bounded`), whose size grows as k^3 instead of 2^k
ENUMERATED_ROTORS = 6
# the bounded method (:func:`_bounded`): weights of the rows (each normalized) by priority, lift and
# lateral force, roll and pitch torque, yaw torque; and a tie-break toward mid-range
_LIFT_WEIGHT, _ROLL_PITCH_WEIGHT, _YAW_WEIGHT, _TIE = 100.0, 30.0, 1.0, 1e-10


def _bounded_iterations(k: int) -> int:
    """Active-set iterations of the bounded allocation for k rotors: each adds or releases one
    bound, starting from mid-range with none active."""
    return 2 * k


def _chol_solve(M, b):
    """Solve M x = b for a symmetric positive definite SX matrix M by a Cholesky factorization
    written out (no pivoting: M is SPD by construction), as SX expressions."""
    n = M.shape[0]
    Lc = [[None] * n for _ in range(n)]
    for j in range(n):
        Lc[j][j] = ca.sqrt(M[j, j] - sum((Lc[j][p] ** 2 for p in range(j)), ca.SX(0)))
        for i in range(j + 1, n):
            Lc[i][j] = (M[i, j] - sum((Lc[i][p] * Lc[j][p] for p in range(j)), ca.SX(0))) / Lc[j][j]
    z = [None] * n
    for i in range(n):
        z[i] = (b[i] - sum((Lc[i][p] * z[p] for p in range(i)), ca.SX(0))) / Lc[i][i]
    x = [None] * n
    for i in reversed(range(n)):
        x[i] = (z[i] - sum((Lc[p][i] * x[p] for p in range(i + 1, n)), ca.SX(0))) / Lc[i][i]
    return ca.vertcat(*x)


def _bounded(layout: "RotorLayout", B: np.ndarray, request: ca.Function, mk: int, lift_rows: list[int]) -> ca.Function:
    """``allocate_bounded``: (u, tau_R) -> the packed allocation outputs, for larger layouts, in a
    fixed number of operations: a weighted least-squares allocation over the box ``|y| <= 1/2``
    (rows of B normalized, weighted by priority: lift and lateral force, roll and pitch, yaw),

        min_y  |W (B y - c)|^2 + tie |y|^2,

    solved by a fixed number of primal active-set iterations from mid-range (Härkegård's method
    for control allocation: each iteration solves the free variables' k x k system by Cholesky,
    then steps to the first bound it meets, adding it, or releases the bound whose multiplier has
    the wrong sign), then polished for the bounds it left active: stage 1, the exact
    minimum-norm solution of all rows (the enumeration's stage 1 when the active set is right);
    else stage 2, the kept rows (all but yaw) made exact by the least change of the free
    variables (yaw given up about as little as the limits allow); else stage 3, lift and lateral
    force made exact that way (roll/pitch given up in the weighted least-squares sense, not
    scaled along their direction as by the enumeration); else 4, the weighted fit.

    ``request``: (u, tau_R) -> (c, u_c), the scaled right-hand side and the lift clipped to its
    range. The iteration is one function folded by a ``mapaccum``: generated C holds it once, in
    a loop, so the code (and its compile time) grows as k^3, not with the iterations."""
    k, m = B.shape[1], B.shape[0]
    scale = 1 / np.linalg.norm(B, axis=1)
    weight = np.full(m, _ROLL_PITCH_WEIGHT)
    weight[lift_rows], weight[m - 1] = _LIFT_WEIGHT, _YAW_WEIGHT
    w = weight * scale
    Bw = B * w[:, None]
    Hd = ca.DM(Bw.T @ Bw + _TIE * np.eye(k))

    z, g = ca.SX.sym("z", 3 * k), ca.SX.sym("g", k)  # (y, upper bound active, lower bound active)
    y, up, low = z[:k], z[k : 2 * k], z[2 * k :]
    free = 1 - up - low
    fixed = 0.5 * up - 0.5 * low
    target = _chol_solve(Hd * (free @ free.T) + ca.diag(1 - free), free * (g - Hd @ fixed) + fixed)
    p = target - y
    # the step to the first bound met along p (1: none met)
    room = ca.if_else(p > 0, (0.5 - y) / ca.fmax(p, 1e-300), ca.if_else(p < 0, (-0.5 - y) / ca.fmin(p, -1e-300), ca.inf))
    room = ca.if_else(free > 0, ca.fmax(room, 0), ca.inf)
    alpha = ca.fmin(ca.mmin(room), 1)
    blocked = alpha < 1
    hits = ca.logic_and(room <= alpha, blocked)
    # at the target: the bound whose multiplier has the wrong sign (the gradient points inward)
    grad = Hd @ target - g
    wrong = ca.if_else(up > 0, grad, ca.if_else(low > 0, -grad, -ca.inf))
    worst = ca.mmax(wrong)
    release = ca.logic_and(ca.logic_and(wrong >= worst, worst > 0), ca.logic_not(blocked))
    y_next = ca.fmin(ca.fmax(ca.if_else(blocked, y + alpha * p, target), -0.5), 0.5)
    up_next = ca.if_else(release, 0, ca.if_else(ca.logic_and(hits, p > 0), 1, up))
    low_next = ca.if_else(release, 0, ca.if_else(ca.logic_and(hits, p < 0), 1, low))
    iteration = ca.Function("allocation_iteration", [z, g], [ca.vertcat(y_next, up_next, low_next)], {"cse": True})
    iterations = _bounded_iterations(k)

    u, tau = ca.SX.sym("u"), ca.SX.sym("tau", 3)
    c, u_c = request(u, tau)
    gradient = ca.Function("allocation_gradient", [u, tau], [ca.DM(Bw.T) @ (w * c)])
    Bd = ca.DM(B)

    def projected(rows, start):
        """``start`` moved by the least change of the free variables onto ``B[rows] y = c[rows]``."""
        Br = Bd[rows, :]
        M = (Br * ca.repmat(free.T, len(rows), 1)) @ Br.T
        M = M + 1e-13 * ca.trace(M) * ca.DM.eye(len(rows))  # positive definite when too few are free
        return start + free * (Br.T @ _chol_solve(M, c[rows] - Br @ start))

    def met(yy, rows):
        ok = ca.mmax(ca.fabs(yy)) <= 0.5 + 1e-9
        return ca.logic_and(ok, ca.mmax(ca.fabs(Bd[rows, :] @ yy - c[rows]) * ca.DM(scale[rows])) <= 1e-9)

    levels = [list(range(m)), list(range(mk)), lift_rows]
    starts = [fixed, y, y]  # stage 1 from the bounds alone: the exact minimum-norm solution
    y_out, stage = y, ca.SX(4)
    for level in (2, 1, 0):
        yl = projected(levels[level], starts[level])
        ok = met(yl, levels[level])
        y_out, stage = ca.if_else(ok, yl, y_out), ca.if_else(ok, level + 1, stage)
    stage = ca.if_else(ca.logic_and(stage == 1, u_c != u), 2, stage)  # lift clipped: not met exactly
    polish = ca.Function("allocation_polish", [z, u, tau], [_packed(layout, y_out, stage)], {"cse": True})

    U, T = ca.MX.sym("u"), ca.MX.sym("tau", 3)
    Z = iteration.mapaccum("allocation_iterations", iterations)(ca.DM.zeros(3 * k), ca.repmat(gradient(U, T), 1, iterations))
    return ca.Function("allocate_bounded", [U, T], [polish(Z[:, -1], U, T)])


def _packed(layout: "RotorLayout", y, stage):
    """The allocation's outputs stacked (rotor variables, thrusts N, wrench, stage) from the
    scaled thrusts ``y`` (SX or MX)."""
    lo, hi = layout.thrust_bounds
    thrusts = (lo + hi) / 2 + (hi - lo) * y
    rotor = ca.sqrt(ca.fmax(thrusts / ca.DM([r.kt for r in layout.rotors]), 0)) if layout.speed_based else thrusts
    return ca.vertcat(rotor, thrusts, ca.DM(layout.wrench_matrix()) @ thrusts, stage)


def _allocation_function(layout: RotorLayout) -> ca.Function:
    """Prioritized allocation as one CasADi expression: exact by enumeration of active sets for
    layouts of up to :data:`ENUMERATED_ROTORS` rotors, by the bounded method (:func:`_bounded`)
    for larger ones.

    Rows: lift u, roll and pitch torque, lateral force (f_x, f_y, tilted layouts only: for parallel
    axes these rows are zero), then yaw torque; m = 4 or 6 rows, the first m - 1 "kept". In scaled
    variables ``y = (f - mid)/(hi - lo)`` (f the thrusts), ``|y_i| <= 1/2``:

    1. min |y|^2 s.t. ``B y = c`` (all m rows): the optimum is the min-norm point with some set of
       bounds active, so every active set of size <= k - m is a candidate;
    2. else keep the m - 1 kept rows exactly and make the yaw torque as close as possible: an LP,
       optimal at a vertex (k - m + 1 bounds active);
    3. else maximize the roll/pitch scale lambda in [0, 1] with lift (and zero lateral force)
       kept: an LP in (y, lambda), optimal at a vertex (lambda free with m - 2 free y, or lambda = 0);
    4. else the least-squares y over all rows, clipped to the box.

    Candidates: stage 1 sum_{s <= k-m} C(k, s) 2^s, stage 2 C(k, m-1) 2^(k-m+1), stage 3
    C(k, m-2) 2^(k-m+2) plus stage 2's count: 85 for a tilted hexarotor (its 6 x 6 system is
    square: one exact candidate, and the stage 2 and 3 vertices of a line and a plane in the box),
    633 for six parallel rotors, but 2145 for 8 tilted ones and 7073 for 8 parallel ones, whose
    generated C gcc could not compile in minutes: past :data:`ENUMERATED_ROTORS` rotors the
    bounded method :func:`_bounded` takes over (exact for feasible requests and, in practice,
    for the yaw priority; roll/pitch given up in the weighted least-squares sense).
    The layout is fixed, so every candidate's linear solve is a constant matrix computed here
    (stage 3's request-dependent column is eliminated with a left null vector); the expression
    is a few multiplications per candidate and a selection.

    When B has full row rank, a request whose minimum-norm solution (stage 1 with no bound active,
    ``y = B^T (B B^T)^{-1} c``) is within the box and whose lift is within range is answered by it
    alone: the returned function (an MX function, kept as a call when called on SX) evaluates the
    enumeration, ``allocate_enumerated`` (or ``allocate_bounded``), only for the other requests.
    """
    W = layout.wrench_matrix()
    k = W.shape[1]
    rows = [5, 0, 1, 3, 4, 2] if layout.tilted else [5, 0, 1, 2]
    A, m = W[rows], len(rows)
    mk = m - 1  # kept rows
    lo, hi = layout.thrust_bounds
    mid, span = (lo + hi) / 2, hi - lo
    B = A * span  # B y = A f - A mid
    u, tau = ca.SX.sym("u"), ca.SX.sym("tau", 3)
    u_min, u_max = float(np.minimum(A[0] * lo, A[0] * hi).sum()), float(np.maximum(A[0] * lo, A[0] * hi).sum())
    u_c = ca.fmin(ca.fmax(u, u_min), u_max)
    c = ca.vertcat(u_c, tau[0], tau[1], ca.DM.zeros(m - 4), tau[2]) - A @ mid

    def feasible(y, extra=None):
        ok = ca.mmax(ca.fabs(y)) <= 0.5 + _FEAS_TOL
        return ok if extra is None else ca.logic_and(ok, extra)

    def select(cands):
        """cands: list of (y, ok, cost); return the feasible y with least cost and whether any was feasible."""
        best_y, best_cost, best_ok = ca.DM.zeros(k), ca.inf, 0
        for y, ok, cost in cands:
            better = ca.logic_and(ok, cost < best_cost)
            best_y = ca.if_else(better, y, best_y)
            best_cost = ca.if_else(better, cost, best_cost)
            best_ok = ca.logic_or(best_ok, ok)
        return best_y, best_ok

    def fixed(S, signs):
        y = ca.SX.zeros(k)
        for i, sg in zip(S, signs):
            y[i] = 0.5 * sg
        return y

    free0 = None
    if np.linalg.matrix_rank(B) == m:  # the minimum-norm solution, no bound active
        free0 = ca.DM(B.T @ np.linalg.inv(B @ B.T)) @ c
    fast = None
    if free0 is not None:
        fast = ca.Function("allocate_unsaturated", [u, tau], [_packed(layout, free0, 1), ca.logic_and(feasible(free0), u_c == u)])
    if k > ENUMERATED_ROTORS:
        request = ca.Function("allocation_request", [u, tau], [c, u_c])
        return _with_fast_path(k, _bounded(layout, B, request, mk, [0, 3, 4] if layout.tilted else [0]), fast)

    # stage 1
    cands = []
    for size in range(0, k - m + 1):
        for S in combinations(range(k), size):
            F = [i for i in range(k) if i not in S]
            BF = B[:, F]
            if np.linalg.matrix_rank(BF) < m:
                continue
            K = BF.T @ np.linalg.inv(BF @ BF.T)
            for signs in product((-1, 1), repeat=size):
                y = fixed(S, signs)
                rhs = c - (B[:, list(S)] @ (0.5 * np.array(signs)) if S else 0)
                y[F] = K @ rhs
                cands.append((y, feasible(y), ca.dot(y, y)))
    y1, ok1 = select(cands)

    # stage 2: kept rows exact; yaw as close as possible
    BK, Bz = B[:mk], B[mk]

    def vertices(rhs, cost):
        """Candidates with mk free y solving BK y = rhs and the others at their bounds."""
        out = []
        for F in combinations(range(k), mk):
            if abs(np.linalg.det(BK[:, F])) < 1e-12 * np.abs(BK).max() ** mk:
                continue
            Kinv = np.linalg.inv(BK[:, F])
            S = [i for i in range(k) if i not in F]
            for signs in product((-1, 1), repeat=len(S)):
                y = fixed(S, signs)
                y[list(F)] = Kinv @ (rhs - BK[:, S] @ (0.5 * np.array(signs)))
                out.append((y, feasible(y), cost(y)))
        return out

    y2, ok2 = select(vertices(c[:mk], lambda y: ca.fabs(ca.dot(ca.DM(Bz), y) - c[mk])))

    # stage 3: max lambda with BK y = c_K - (1 - lambda) d, d the roll/pitch request
    d = ca.vertcat(0, tau[0], tau[1], ca.DM.zeros(mk - 3))
    base = c[:mk] - d
    cands = []
    for F in combinations(range(k), mk - 1):  # lambda free, mk - 1 free y
        BF = BK[:, F]
        if np.linalg.matrix_rank(BF) < mk - 1:
            continue
        # [BF, -d] (y_F, lambda) = rhs: n^T BF = 0 gives lambda = -n.rhs / n.d, then y_F = BF^+ (rhs + lambda d);
        # det([BF, -d]) = -(n.d) det([BF, n]), the same singularity test as a direct solve
        n = np.linalg.svd(BF)[0][:, -1]
        g = np.linalg.det(np.c_[BF, n])
        P = np.linalg.pinv(BF)
        nd = ca.dot(ca.DM(n), d)
        S = [i for i in range(k) if i not in F]
        for signs in product((-1, 1), repeat=len(S)):
            y = fixed(S, signs)
            rhs = base - BK[:, S] @ (0.5 * np.array(signs))
            lam = -ca.dot(ca.DM(n), rhs) / nd
            y[list(F)] = P @ (rhs + lam * d)
            ok = feasible(y, ca.logic_and(lam >= -_FEAS_TOL, lam <= 1 + _FEAS_TOL))
            ok = ca.logic_and(ok, ca.fabs(g * nd) > 1e-12)
            cands.append((y, ok, -lam))
    cands += vertices(base, lambda y: ca.DM(0.0))  # lambda = 0
    y3, ok3 = select(cands)

    fallback = ca.fmin(ca.fmax(ca.DM(np.linalg.pinv(B)) @ c, -0.5), 0.5)
    y = ca.if_else(ok1, y1, ca.if_else(ok2, y2, ca.if_else(ok3, y3, fallback)))
    stage = ca.if_else(ok1, 1, ca.if_else(ok2, 2, ca.if_else(ok3, 3, 4)))
    stage = ca.if_else(ca.logic_and(stage == 1, u_c != u), 2, stage)  # lift clipped: not met exactly
    return _with_fast_path(k, ca.Function("allocate_enumerated", [u, tau], [_packed(layout, y, stage)]), fast)


def _with_fast_path(k: int, saturated: ca.Function, fast: ca.Function | None) -> ca.Function:
    """The allocation function ``allocate`` (u, tau_R) -> (rotor, thrusts, wrench, stage) of k
    rotors from ``saturated`` (u, tau_R) -> its packed outputs, and the fast path ``fast``
    (u, tau_R) -> (packed outputs of the minimum-norm solution, whether it is the answer): when it
    is, ``saturated`` is a conditional call skipped at run time."""
    names = (["u", "tau_R"], ["rotor", "thrusts", "wrench", "stage"])
    sizes = np.cumsum([0, k, k, 6, 1]).tolist()
    U, T, packed = ca.MX.sym("u"), ca.MX.sym("tau", 3), ca.MX.sym("packed", sizes[-1])
    if fast is None:  # no exact unconstrained solution: every request needs the saturated branch
        return ca.Function("allocate", [U, T], ca.vertsplit(saturated(U, T), sizes), *names, {"never_inline": True})
    # Fast path: the first stage-1 candidate (no bound active) is the minimum of |y|^2 over B y = c,
    # so when it is within the box and the lift within its range it is the allocation; only
    # otherwise does the saturated branch run (a conditional call, skipped at run time).
    keep = ca.Function("keep", [U, T, packed], [packed])
    switch = ca.Function.conditional("allocate_switch", [keep], ca.Function("saturated", [U, T, packed], [saturated(U, T)]))
    out, ok = fast(U, T)
    return ca.Function("allocate", [U, T], ca.vertsplit(switch(1 - ok, U, T, out), sizes), *names, {"never_inline": True})


# Hexrotor preset (paper §5: Y6, three spokes at 120 degrees): 0.275 m spokes and 10-inch
# (0.127 m radius) propellers, kt and km typical of 10-inch propellers on 4S motors
# (hover at about 510 rad/s for the 1.9 kg vehicle).
HEXROTOR_Y6 = dict(name="y6", arm_length=0.275, kt=1.2e-5, km=1.5e-7, min_speed=100.0, max_speed=1000.0, radius=0.127)


@dataclass(frozen=True, eq=False)
class Actuators:
    """Rotors between controller and plant: layout and first-order motor time constant (s, 0 = ideal).

    The rotor variables (lagged, recorded) are the speeds (rad/s) of speed rotors, the thrusts (N)
    of thrust rotors.
    """

    layout: RotorLayout
    time_constant: float = 0.0

    def __post_init__(self):
        if not isinstance(self.layout, RotorLayout):
            raise LayoutError(f"layout: expected an aeromanip.rotors.RotorLayout, got {type(self.layout).__name__}")
        tc = float(_numbers(self.time_constant, "time_constant", 1).ravel()[0])
        if tc < 0:
            raise LayoutError(f"time_constant: the motor time constant must be >= 0 s, got {tc:g}")
        object.__setattr__(self, "time_constant", tc)

    @property
    def k(self) -> int:
        return len(self.layout.rotors)

    @property
    def names(self) -> list[str]:
        """Record columns of the rotor variables: ``w_i`` (speeds) or ``f_i`` (thrusts)."""
        return [f"{'w' if self.layout.speed_based else 'f'}_{i + 1}" for i in range(self.k)]

    def hover(self, lift: float) -> np.ndarray:
        """Rotor variables of the allocation of lift (N) with zero torque: the motors' start state."""
        return np.array(self.layout.f_allocate(lift, np.zeros(3))[0]).ravel()
