"""Pinocchio as the reference: our state and input orders mapped to its free-flyer model."""

from pathlib import Path

import numpy as np
import pinocchio as pin


class PinRef:
    """A Pinocchio free-flyer model of the same description, with our orders mapped to its.

    Our r and xi follow ``model.joint_names`` with xi = (omega, v0, r_dot); Pinocchio orders joints
    depth-first, its free flyer (v0, omega), and a continuous joint has two coordinates (cos, sin).
    """

    def __init__(self, pm, model):
        self.pm, self.pd = pm, pm.createData()
        joints = [pm.joints[pm.getJointId(n)] for n in model.joint_names]
        self.iq = [(j.idx_q, j.nq) for j in joints]
        self.perm = np.r_[3, 4, 5, 0, 1, 2, [j.idx_v for j in joints]].astype(int)

    @classmethod
    def from_file(cls, path, model):
        return cls.from_text(Path(path).read_text(), model)

    @classmethod
    def from_text(cls, text, model):
        return cls(pin.buildModelFromXML(text, pin.JointModelFreeFlyer()), model)

    def q(self, p0, R, r):
        q = np.zeros(self.pm.nq)
        q[:3] = p0
        q[3:7] = pin.Quaternion(R).coeffs()  # (x, y, z, w)
        for (i, nq), rk in zip(self.iq, r):
            q[i : i + nq] = rk if nq == 1 else (np.cos(rk), np.sin(rk))
        return q

    def v(self, xi):
        """Pinocchio velocity (or generalized force) from ours."""
        v = np.empty(self.pm.nv)
        v[self.perm] = xi
        return v

    def mass_matrix(self, q):
        M = pin.crba(self.pm, self.pd, q)
        M = np.triu(M) + np.triu(M, 1).T
        return M[np.ix_(self.perm, self.perm)]

    def forward_dynamics(self, q, xi, u, tau):
        """Our d xi/dt from Pinocchio's ABA, lift u along base z and tau = (tau_R, tau_r)."""
        return pin.aba(self.pm, self.pd, q, self.v(xi), self.v(np.r_[tau[:3], 0.0, 0.0, u, tau[3:]]))[self.perm]

    def inverse_dynamics(self, q, xi, xidot):
        """Our (wrench, tau_r) from Pinocchio's RNEA: base torque, base force, joint torques."""
        return pin.rnea(self.pm, self.pd, q, self.v(xi), self.v(xidot))[self.perm]
