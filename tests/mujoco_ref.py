"""MuJoCo's model of a URDF with a free base, set up to match our plant (shared by the tests)."""

import casadi as ca
import mujoco
import numpy as np

from aeromanip.lie import quat_from_rot

_Rs = ca.SX.sym("R", 3, 3)
_quat = ca.Function("quat", [_Rs], [quat_from_rot(_Rs)])


def mj_setup(path, model, dt=1e-3):
    """MuJoCo's own model of the URDF, with a free base on the model's base link; mesh geoms are
    dropped (a URDF's inertia is explicit, and published files come without their meshes).

    Compiled from the spec, not through MJCF text: MuJoCo writes MJCF with 6 significant digits,
    which alone moves the accelerations by 1e-8 relative.
    """
    spec = mujoco.MjSpec.from_file(str(path))
    for g in [g for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH]:
        spec.delete(g)
    for mesh in list(spec.meshes):
        spec.delete(mesh)
    spec.body(model.description.base).add_freejoint()
    spec.option.timestep = dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.gravity = [0, 0, -model.gravity]
    # the URDF's joint limits become MuJoCo constraints; our dynamics have none
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    m = spec.compile()
    m.dof_damping[:] = 0  # the URDF's joint damping: our free dynamics have none (the plant's option)
    d = mujoco.MjData(m)
    jq = np.array([m.jnt_qposadr[m.joint(n).id] for n in model.joint_names], int)
    jv = np.array([m.jnt_dofadr[m.joint(n).id] for n in model.joint_names], int)
    return m, d, jq, jv


def set_state(m, d, jq, jv, p0, R, r, xi):
    """MuJoCo's state ``d`` of our plant state (p0, R, r, xi = (omega0, v0, r_dot)): the free
    joint's world-frame linear velocity of the body origin and local angular velocity."""
    d.qpos[:3] = p0
    d.qpos[3:7] = np.array(_quat(R)).ravel()
    d.qpos[jq] = r
    d.qvel[:3] = R @ xi[3:6]  # MuJoCo: world-frame linear velocity of the body origin
    d.qvel[3:6] = xi[0:3]  # local angular velocity
    d.qvel[jv] = xi[6:]
