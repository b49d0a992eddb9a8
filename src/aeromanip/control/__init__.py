"""Backstepping trajectory-tracking controllers: ``euler`` (Prop. 1) and ``geometric`` (Prop. 3)."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from aeromanip.control.core import Check, Reference, com_coordinates
from aeromanip.control.gains import GainError, Gains
from aeromanip.dynamics import euler as ed
from aeromanip.model import Model
from aeromanip.model.state import StateLayout

KINDS = ("euler", "geometric")
RETRACTION_NAMES = ("exp", "cay", "rod2")
LAW_OUTPUTS = ["uddot", "tau", "V", "Vdot_design", "com", "com_ref", "joints_ref", "margins", "values"]


@dataclass(eq=False)
class Controller:
    """A control law as a CasADi function of (t, x, u, u_dot, ref) with x the plant state and ref
    the reference's waypoint values (``reference.values``; see :class:`Reference`).

    ``law`` outputs: ``uddot`` (N/s^2), ``tau = (tau_R, tau_r)`` (N m), ``V``, ``Vdot_design``, the CoM
    and its reference (world, m), the joint reference (rad), and the margins and values of ``checks``.
    """

    kind: str
    retraction: str | None
    model: Model
    reference: Reference
    gains: Gains
    law: ca.Function
    checks: list[Check]
    _evaluate: object = field(default=None, repr=False)

    def __call__(self, t, x, u, udot) -> dict:
        """Evaluate the law once; returns a dict of fresh arrays (floats for scalar outputs)."""
        if self._evaluate is None:
            self._evaluate = self.evaluator()
        out = self._evaluate(t, x, u, udot)
        return {k: v.copy() if v.size > 1 else float(v[0]) for k, v in out.items()}

    def evaluator(self):
        """A fast callable ``(t, x, u, udot) -> dict of output views`` for loops driven from Python,
        with the reference's own waypoint values.

        It runs the compiled law (see :mod:`aeromanip.compiled`) through CasADi's buffer interface,
        without allocating: the returned arrays are overwritten by the next call.
        """
        from aeromanip.compiled import BufferedCall, compile_function

        law = self.law
        v = ca.SX.sym("v", law.nnz_in())
        args = ca.vertsplit(v, np.cumsum([0] + [law.nnz_in(i) for i in range(law.n_in())]).tolist())
        packed = ca.Function(f"{self.kind}_packed", [v], [ca.vertcat(*[ca.vec(o) for o in law.call(args)])], {"cse": True})
        b = BufferedCall.of(compile_function(packed))
        inp, out, trigger = b.inp, b.out, b.call
        ends = np.cumsum([law.nnz_out(i) for i in range(law.n_out())])
        views = {k: out[a:b] for k, a, b in zip(LAW_OUTPUTS, np.r_[0, ends[:-1]], ends)}
        nx = law.nnz_in(1)
        inp[3 + nx :] = self.reference.values

        def evaluate(t, x, u, udot):
            inp[0] = t
            inp[1 : 1 + nx] = x
            inp[1 + nx] = u
            inp[2 + nx] = udot
            trigger()
            return views

        evaluate.buffer = b  # keeps the buffer (and the arrays it points to) alive with the callable
        return evaluate


def make_controller(
    model: Model,
    reference: Reference,
    kind: str = "geometric",
    retraction: str = "cay",
    gains: Gains | None = None,
    targets=None,
    cross_sign: float = 1.0,
) -> Controller:
    """Build the ``kind`` controller for ``model`` tracking ``reference``."""
    from aeromanip.control.euler import euler_law
    from aeromanip.control.geometric import geometric_law

    if kind not in KINDS:
        raise ValueError(f"controller.kind: unknown kind '{kind}' (known: {', '.join(KINDS)})")
    gains = gains or Gains.build(model)
    L = StateLayout(model.n)
    x = ca.SX.sym("x", L.size)
    t, u, udot = ca.SX.sym("t"), ca.SX.sym("u"), ca.SX.sym("udot")
    p0, R, r, xi_s = L.split(x)
    p, pdot = com_coordinates(model, R, r, xi_s, p0)
    omega, rdot = xi_s[0:3], xi_s[6:]
    if kind == "geometric":
        if retraction not in RETRACTION_NAMES:
            raise ValueError(f"controller.retraction: unknown retraction '{retraction}' (known: {', '.join(RETRACTION_NAMES)})")
        _, sym, law = geometric_law(model, reference, gains, retraction, targets, cross_sign)
        args = dict(t=t, p=p, pdot=pdot, R=R, r=r, omega=omega, rdot=rdot, u=u, udot=udot)
    else:
        retraction = None
        _, sym, law = euler_law(model, reference, gains, targets)
        eta = ed.euler_angles(R)
        args = dict(t=t, p=p, pdot=pdot, eta=eta, etadot=ca.solve(ed.euler_rate_map(eta), omega), r=r, rdot=rdot, u=u, udot=udot)
    names = list(sym)
    outs = [getattr(law, k) for k in ("uddot", "tau", "V", "Vdot_design", "com", "com_ref", "joints_ref", "margins", "values")]
    P = reference.symbol
    inner = ca.Function(f"{kind}_inner", [*[sym[k] for k in names], P], outs)
    f = ca.Function(f"{kind}_law", [t, x, u, udot, P], inner(*[args[k] for k in names], P), ["t", "x", "u", "udot", "ref"], LAW_OUTPUTS)
    return Controller(kind, retraction, model, reference, gains, f, law.checks)


__all__ = ["Controller", "GainError", "Gains", "KINDS", "RETRACTION_NAMES", "Reference", "make_controller"]
