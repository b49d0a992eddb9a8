"""SO(3) toolkit as CasADi expressions (paper §4.2 with docs/ERRATA.md §1-3, §8).

Every function takes and returns CasADi expressions (SX, MX or DM), so the same formula serves
symbolic differentiation, code generation and numeric evaluation. A retraction
``theta: R^3 -> SO(3)`` comes with

* ``fwd(rho)`` and ``inv(R)`` (the map and its inverse),
* ``cmap(rho)``: the matrix C(rho) of Definition 4.2, ``theta(rho) = I + hat(rho) C(rho)``,
* ``dtheta(rho)``: the body-trivialized differential, ``(theta^T d theta)^vee = dtheta(rho) d rho``,
* ``G(rho) = dtheta(rho)^{-1}``, so that ``d rho/dt = G(rho) omega`` (docs/ERRATA.md §8).

All three retractions agree with ``exp`` to first order: ``theta(rho) = I + hat(rho) + O(|rho|^2)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import casadi as ca

# Below this squared angle the trigonometric ratios switch to their Taylor series; the first
# omitted term is then below 1e-18 relative.
_SMALL2 = 1e-6


def hat(w):
    """Skew matrix of a 3-vector, ``hat(w) @ x = w x x`` (36, corrected by docs/ERRATA.md §1)."""
    return ca.vertcat(
        ca.horzcat(0, -w[2], w[1]),
        ca.horzcat(w[2], 0, -w[0]),
        ca.horzcat(-w[1], w[0], 0),
    )


def vee(W):
    """Inverse of :func:`hat`: ``(W[2,1], W[0,2], W[1,0])`` (docs/ERRATA.md §1)."""
    return ca.vertcat(W[2, 1], W[0, 2], W[1, 0])


def _ratios(rho):
    """Return ``(t^2, sin t/t, (1-cos t)/t^2, (t-sin t)/t^3)`` for ``t = |rho|``, smooth at 0."""
    t2 = ca.dot(rho, rho)
    small = t2 < _SMALL2
    t2s = ca.if_else(small, 1.0, t2)  # keeps the unused branch (and its derivative) finite
    t = ca.sqrt(t2s)
    a = ca.if_else(small, 1 - t2 / 6 + t2**2 / 120, ca.sin(t) / t)
    b = ca.if_else(small, 0.5 - t2 / 24 + t2**2 / 720, (1 - ca.cos(t)) / t2s)
    c = ca.if_else(small, 1.0 / 6 - t2 / 120 + t2**2 / 5040, (t - ca.sin(t)) / (t2s * t))
    return t2, a, b, c


def quat_from_rot(R):
    """Unit quaternion ``(w, x, y, z)`` with ``w >= 0`` of a rotation matrix (Shepperd's method).

    The branch with the largest of ``trace R, R00, R11, R22`` is used, so the result is accurate
    for every rotation, including angles at and near pi. The branch is chosen first, as exclusive
    flags, and only its square root and quotients are formed (the sign of ``w`` folded into the
    scale): about 80 operations rather than four branches' worth.
    """
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    d = [tr, R[0, 0], R[1, 1], R[2, 2]]
    b0 = ca.logic_and(ca.logic_and(d[0] >= d[1], d[0] >= d[2]), d[0] >= d[3])  # the first of d >= all later ones
    b1 = ca.logic_and(ca.logic_and(d[1] >= d[2], d[1] >= d[3]), ca.logic_not(b0))
    b2 = ca.logic_and(ca.logic_and(d[2] >= d[3], ca.logic_not(b0)), ca.logic_not(b1))
    flags = [b0, b1, b2, ca.logic_not(ca.logic_or(ca.logic_or(b0, b1), b2))]

    def pick(values):  # the value of the branch taken (None: a branch that cannot be taken)
        return sum((ca.if_else(f, v, 0) for f, v in zip(flags, values) if v is not None), ca.SX(0))

    radicand = pick([1 + tr, 1 + R[0, 0] - R[1, 1] - R[2, 2], 1 - R[0, 0] + R[1, 1] - R[2, 2], 1 - R[0, 0] - R[1, 1] + R[2, 2]])
    s = ca.sqrt(ca.fmax(radicand, 1e-300)) * 2  # 4 |q_k| for the branch's k
    D21, D02, D10 = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    S01, S02, S12 = R[0, 1] + R[1, 0], R[0, 2] + R[2, 0], R[1, 2] + R[2, 1]
    numerators = [[None, D21, D02, D10], [D21, None, S01, S02], [D02, S01, None, S12], [D10, S02, S12, None]]
    s = ca.if_else(pick(numerators[0]) < 0, -s, s)  # w >= 0
    return ca.vertcat(*[ca.if_else(flags[k], s / 4, 0) + pick(numerators[k]) / s for k in range(4)])


def rot_from_quat(q):
    """Rotation matrix of a unit quaternion ``(w, x, y, z)``."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        ca.horzcat(2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        ca.horzcat(2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )


# --- exponential map (37)-(39) -------------------------------------------------------------------


def exp(rho):
    """Rotation ``exp(hat(rho))`` (37), rho in rad."""
    _, a, b, _ = _ratios(rho)
    P = hat(rho)
    return ca.DM.eye(3) + a * P + b * (P @ P)


def log(R):
    """Rotation vector of R, ``|rho| <= pi`` (38 with docs/ERRATA.md §2), accurate at and near pi.

    Computed from the quaternion: ``rho = 2 atan2(|q_v|, q_w) q_v/|q_v|``.
    """
    q = quat_from_rot(R)
    qv = q[1:]
    n2 = ca.dot(qv, qv)
    small = n2 < _SMALL2
    n = ca.sqrt(ca.if_else(small, 1.0, n2))
    # 2 atan2(n, w)/n, with its series in n for small n (w ~ 1 there)
    w = q[0]
    k = ca.if_else(small, 2 / w * (1 - n2 / (3 * w**2) + n2**2 / (5 * w**4)), 2 * ca.atan2(n, w) / n)
    return k * qv


def cmap_exp(rho):
    """C-map of exp (39): ``exp(rho) = I + hat(rho) C(rho)``."""
    _, a, b, _ = _ratios(rho)
    return a * ca.DM.eye(3) + b * hat(rho)


def dexp(x):
    """Left-trivialized differential of exp: ``I + (1-cos t)/t^2 hat(x) + (t-sin t)/t^3 hat(x)^2``."""
    _, _, b, c = _ratios(x)
    P = hat(x)
    return ca.DM.eye(3) + b * P + c * (P @ P)


def dexp_inv(x, v=None):
    """Inverse of :func:`dexp`: ``I - hat(x)/2 + (1/t^2)(1 - (t/2) cot(t/2)) hat(x)^2``, or its
    product with ``v`` (a 3-vector or 3 x k), by cross products rather than matrices."""
    t2 = ca.dot(x, x)
    small = t2 < _SMALL2
    t2s = ca.if_else(small, 1.0, t2)
    t = ca.sqrt(t2s)
    e = ca.if_else(small, 1.0 / 12 + t2 / 720 + t2**2 / 30240, (1 - (t / 2) / ca.tan(t / 2)) / t2s)
    v = ca.DM.eye(3) if v is None else v
    Pv = hat(x) @ v
    return v - Pv / 2 + e * (hat(x) @ Pv)


def dtheta_exp(rho):
    """Body-trivialized differential of exp: ``dexp(-rho)`` (docs/ERRATA.md §8)."""
    return dexp(-rho)


def G_exp(rho, omega=None):
    """``G = dexp(-rho)^{-1}``, so that ``d rho/dt = G omega`` for ``R = exp(rho)`` (docs/ERRATA.md §8);
    with ``omega``, the product ``G omega``."""
    return dexp_inv(-rho, omega)


# --- Cayley map (40)-(42) --------------------------------------------------------------------------


def cay(rho):
    """Cayley map (40): ``I + 4/(4+|rho|^2) (hat(rho) + hat(rho)^2/2)``."""
    P = hat(rho)
    return ca.DM.eye(3) + 4 / (4 + ca.dot(rho, rho)) * (P + P @ P / 2)


def cay_inv(R):
    """Inverse Cayley map (41), in closed form ``2 vee(R - R^T)/(1 + trace R)``; singular at pi."""
    return 2 * vee(R - R.T) / (1 + R[0, 0] + R[1, 1] + R[2, 2])


def cmap_cay(rho):
    """C-map of cay (42 with docs/ERRATA.md §3): ``4/(4+|rho|^2) (I + hat(rho)/2)``."""
    return 4 / (4 + ca.dot(rho, rho)) * (ca.DM.eye(3) + hat(rho) / 2)


def dtheta_cay(rho):
    """Body-trivialized differential of cay: ``4/(4+|rho|^2) (I - hat(rho)/2)``."""
    return 4 / (4 + ca.dot(rho, rho)) * (ca.DM.eye(3) - hat(rho) / 2)


def G_cay(rho):
    """``G = I + hat(rho)/2 + rho rho^T/4`` (docs/ERRATA.md §8)."""
    return ca.DM.eye(3) + hat(rho) / 2 + rho @ rho.T / 4


# --- modified Rodrigues parameters, scaled rho = 4 s (docs/ERRATA.md §8) -------------------------


def rod2(rho):
    """Modified-Rodrigues retraction with ``s = rho/4 = n tan(angle/4)`` (docs/ERRATA.md §8).

    ``R = I + (4(1-|s|^2) hat(s) + 8 hat(s)^2)/(1+|s|^2)^2``; defined for every rho and covers
    rotations up to 2 pi.
    """
    s = rho / 4
    s2 = ca.dot(s, s)
    P = hat(s)
    return ca.DM.eye(3) + (4 * (1 - s2) * P + 8 * (P @ P)) / (1 + s2) ** 2


def rod2_inv(R):
    """Inverse of :func:`rod2` with ``|s| <= 1`` (angle <= pi): ``rho = 4 q_v/(1 + q_w)``."""
    q = quat_from_rot(R)
    return 4 * q[1:] / (1 + q[0])


def cmap_rod2(rho):
    """C-map of rod2: ``((1-|s|^2) I + 2 hat(s))/(1+|s|^2)^2`` with ``s = rho/4``."""
    s = rho / 4
    s2 = ca.dot(s, s)
    return ((1 - s2) * ca.DM.eye(3) + 2 * hat(s)) / (1 + s2) ** 2


def dtheta_rod2(rho):
    """Body-trivialized differential of rod2: ``((1-|s|^2) I - 2 hat(s) + 2 s s^T)/(1+|s|^2)^2``."""
    s = rho / 4
    s2 = ca.dot(s, s)
    return ((1 - s2) * ca.DM.eye(3) - 2 * hat(s) + 2 * s @ s.T) / (1 + s2) ** 2


def G_rod2(rho):
    """``G = (1-|s|^2) I + 2 hat(s) + 2 s s^T`` with ``s = rho/4`` (docs/ERRATA.md §8, scaled by 4)."""
    s = rho / 4
    return (1 - ca.dot(s, s)) * ca.DM.eye(3) + 2 * hat(s) + 2 * s @ s.T


@dataclass(frozen=True)
class Retraction:
    """A retraction ``theta: R^3 -> SO(3)`` with its inverse, C-map and differentials (§4.2)."""

    name: str
    fwd: Callable
    inv: Callable
    cmap: Callable
    dtheta: Callable
    G: Callable


RETRACTIONS: dict[str, Retraction] = {
    "exp": Retraction("exp", exp, log, cmap_exp, dtheta_exp, G_exp),
    "cay": Retraction("cay", cay, cay_inv, cmap_cay, dtheta_cay, G_cay),
    "rod2": Retraction("rod2", rod2, rod2_inv, cmap_rod2, dtheta_rod2, G_rod2),
}
