"""MJCF through MuJoCo's compiler: inertias, kinematics, mass matrix, CoM and forward dynamics
equal MuJoCo's for the same file; joint data as written; URDF or MJCF by content; named errors."""

import math
import shutil
from functools import cache
from pathlib import Path

import mujoco
import re

import numpy as np
import pytest

from aeromanip import ModelError, load_mjcf, load_model, load_urdf

from mujoco_ref import set_state

DATA = Path(__file__).parents[1] / "data"
MJCF = DATA / "mjcf"
FILES = ["quad_x2.xml", "tilted_hex.xml", "quad_arm.xml"]


@cache
def setup(name):
    """(our model, MuJoCo model without losses or constraints, data, qpos and dof addresses of r)."""
    model = load_mjcf(MJCF / name)
    m = mujoco.MjSpec.from_file(str(MJCF / name)).compile()
    # our dynamics have no damping, friction loss or limits: compare without them, and without the
    # actuators (MuJoCo clamps ctrl = 0 into a ctrlrange such as 0.5..10)
    m.dof_damping[:] = 0
    m.dof_frictionloss[:] = 0
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT | mujoco.mjtDisableBit.mjDSBL_ACTUATION
    m.opt.gravity[:] = [0, 0, -model.gravity]
    ids = {m.joint(i).name or f"joint{i}": i for i in range(m.njnt)}  # an unnamed joint is named by its id
    jq = np.array([m.jnt_qposadr[ids[n]] for n in model.joint_names], int)
    jv = np.array([m.jnt_dofadr[ids[n]] for n in model.joint_names], int)
    return model, m, mujoco.MjData(m), jq, jv


def random_rotation(rng):
    q = rng.normal(size=4)
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q / np.linalg.norm(q))
    return R.reshape(3, 3)


def random_state(rng, model):
    """(p0, R, r, xi): r in rad or m (no limits apply: MuJoCo's constraints are off)."""
    return rng.normal(size=3), random_rotation(rng), rng.uniform(-1.5, 1.5, model.n), rng.normal(size=model.nv)


def xi_to_qvel(R, n, jv, nv):
    """T with qvel = T xi: MuJoCo's free joint takes the world-frame linear velocity of the body
    origin, then the body-frame angular velocity; ours is (omega0, v0) both in the base frame."""
    T = np.zeros((nv, 6 + n))
    T[0:3, 3:6] = R
    T[3:6, 0:3] = np.eye(3)
    T[jv, 6:] = np.eye(n)
    return T


def pose(xpos, xmat):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = np.reshape(xmat, (3, 3)), xpos
    return T


def base_of(m, model):
    return m.body(model.description.base).id


@pytest.mark.parametrize("name", FILES)
def test_mass_and_body_inertias_equal_mujocos(name):
    model, m, d, _, _ = setup(name)
    b0 = base_of(m, model)
    assert model.total_mass == pytest.approx(m.body_subtreemass[b0], rel=1e-14)
    mujoco.mj_resetData(m, d)
    mujoco.mj_kinematics(m, d)
    for b in range(b0, m.nbody):
        body = model.description.bodies[m.body(b).name or f"body{b}"]
        # MuJoCo's inertia frame in the world, brought into the body frame
        Rb, Ri = d.xmat[b].reshape(3, 3), d.ximat[b].reshape(3, 3)
        I_world = Ri @ np.diag(m.body_inertia[b]) @ Ri.T
        assert body.mass == m.body_mass[b]
        np.testing.assert_allclose(body.com, Rb.T @ (d.xipos[b] - d.xpos[b]), rtol=0, atol=1e-14)
        np.testing.assert_allclose(body.inertia, Rb.T @ I_world @ Rb, rtol=0, atol=1e-15)


def test_masses_are_those_written_in_the_files():
    # sums of the masses in the XML: geoms (quad_x2), inertials (tilted_hex), both (quad_arm)
    for name, mass in (("quad_x2.xml", 0.6 + 0.35 + 4 * 0.05 + 4 * 0.04), ("tilted_hex.xml", 2.1 + 0.6),
                       ("quad_arm.xml", 1.4 + 0.12 + 0.08 + 0.05 + 0.02 + 0.06)):
        assert setup(name)[0].total_mass == pytest.approx(mass, rel=1e-14)
    hex_ = setup("tilted_hex.xml")[0].description.bodies["hex"]
    np.testing.assert_allclose(hex_.com, [0.01, -0.005, 0.02])
    np.testing.assert_allclose(hex_.inertia, [[0.031, 0.0012, -0.0008], [0.0012, 0.029, 0.0005], [-0.0008, 0.0005, 0.052]], atol=1e-15)


@pytest.mark.parametrize("name", FILES)
def test_frames_match_mujoco_kinematics(name):
    model, m, d, jq, jv = setup(name)
    b0, rng = base_of(m, model), np.random.default_rng(3)
    for _ in range(10):
        p0, R, r, xi = random_state(rng, model)
        set_state(m, d, jq, jv, p0, R, r, xi)
        mujoco.mj_kinematics(m, d)
        base = np.linalg.inv(pose(d.xpos[b0], d.xmat[b0]))
        for b in range(b0, m.nbody):
            got = model.frame_pose(m.body(b).name or f"body{b}", r)
            np.testing.assert_allclose(got, base @ pose(d.xpos[b], d.xmat[b]), rtol=0, atol=1e-12)
        for s in range(m.nsite):
            got = model.frame_pose(m.site(s).name, r)
            np.testing.assert_allclose(got, base @ pose(d.site_xpos[s], d.site_xmat[s]), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", FILES)
def test_mass_matrix_and_com_match_mujoco(name):
    model, m, d, jq, jv = setup(name)
    b0, rng = base_of(m, model), np.random.default_rng(7)
    for _ in range(20):
        p0, R, r, xi = random_state(rng, model)
        set_state(m, d, jq, jv, p0, R, r, xi)
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        T = xi_to_qvel(R, model.n, jv, m.nv)
        Ms = model.mass_matrix(r)
        assert np.abs(Ms - T.T @ M @ T).max() < 1e-9 * np.abs(Ms).max()
        np.testing.assert_allclose(p0 + R @ model.com(r), d.subtree_com[b0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", FILES)
def test_forward_dynamics_match_mujoco(name):
    model, m, d, jq, jv = setup(name)
    rng = np.random.default_rng(13)
    for _ in range(20):
        p0, R, r, xi = random_state(rng, model)
        u, tau = rng.uniform(5, 30), rng.normal(size=3 + model.n)
        set_state(m, d, jq, jv, p0, R, r, xi)
        d.qfrc_applied[:] = 0
        d.qfrc_applied[:3] = R @ np.array([0, 0, u])  # lift along base z at the base origin, world frame
        d.qfrc_applied[3:6] = tau[:3]
        d.qfrc_applied[jv] = tau[3:]
        mujoco.mj_forward(m, d)
        # MuJoCo's linear acceleration is d/dt of the world-frame velocity: ours is d/dt (R^T v_world)
        expected = np.r_[d.qacc[3:6], R.T @ d.qacc[:3] - np.cross(xi[:3], xi[3:6]), d.qacc[jv]]
        got = model.forward_dynamics(R, r, xi, u, tau)
        assert np.abs(got - expected).max() < 1e-9 * max(1.0, np.abs(expected).max())


def test_joints_are_read_as_written():
    model = setup("quad_arm.xml")[0]
    assert model.joint_names == ["shoulder", "elbow", "extend", "joint4"]  # unnamed joint: by its MuJoCo id
    j = {jt.name: jt for jt in model.description.joints}
    sh, el, ex, g = j["shoulder"], j["elbow"], j["extend"], j["joint4"]
    assert (sh.type, sh.lower, sh.upper) == ("revolute", pytest.approx(-math.pi / 2, abs=1e-15), pytest.approx(math.pi / 2, abs=1e-15))
    assert (sh.damping, sh.friction) == (0.1, 0.05)
    assert sh.effort == 2.0  # actuatorfrcrange 3 N m, but its motor gives at most gear 2 x ctrl 1
    assert (el.type, el.effort) == ("continuous", 0.5)  # forcerange 0.5 below ctrlrange 10
    np.testing.assert_allclose(el.axis, [math.sqrt(0.5), math.sqrt(0.5), 0.0], atol=1e-15)
    assert (ex.type, ex.lower, ex.upper, ex.damping, ex.effort) == ("prismatic", 0.0, 0.1, 0.3, math.inf)
    assert g.type == "continuous" and "body6" in model.frame_names and "tip" in model.frame_names
    # bodies outside the vehicle are not part of it
    assert "post" not in setup("quad_x2.xml")[0].frame_names


def test_load_model_chooses_by_content(tmp_path):
    shutil.copy(DATA / "chain4.urdf", tmp_path / "robot.xml")
    shutil.copy(MJCF / "tilted_hex.xml", tmp_path / "drone.urdf")
    urdf = load_model(tmp_path / "robot.xml")
    assert urdf.rotors is None and urdf.joint_names == load_urdf(DATA / "chain4.urdf").joint_names
    mjcf = load_model(tmp_path / "drone.urdf")
    assert mjcf.description.base == "hex" and len(mjcf.rotors.rotors) == 6


def test_base_link_on_a_site_fixed_to_the_free_body():
    model, m, d, _, _ = setup("tilted_hex.xml")
    imu = load_mjcf(MJCF / "tilted_hex.xml", base_link="imu")
    mujoco.mj_resetData(m, d)
    mujoco.mj_forward(m, d)
    s = m.site("imu").id
    X = np.linalg.inv(pose(d.site_xpos[s], d.site_xmat[s]))
    np.testing.assert_allclose(imu.com([]), X[:3, :3] @ d.subtree_com[m.body("hex").id] + X[:3, 3], atol=1e-14)
    for rotor, site in zip(imu.rotors.rotors, ["r1", "r2", "r3", "r4", "r5", "r6"]):
        k = m.site(site).id
        np.testing.assert_allclose(rotor.position, X[:3, :3] @ d.site_xpos[k] + X[:3, 3], atol=1e-14)
    with pytest.raises(ModelError, match=r"quad_arm.xml: base_link 'tip' is not fixed to the free body 'base': joint 'extend'"):
        load_mjcf(MJCF / "quad_arm.xml", base_link="tip")


BODY = '<body name="{0}"><inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>{1}</body>'


def mjcf(*bodies, actuators=""):
    return f'<mujoco model="bad"><worldbody>{"".join(bodies)}</worldbody><actuator>{actuators}</actuator></mujoco>'


X2_SITES = "".join(f'<site name="s{i}" pos="{x} {y} 0"/>' for i, (x, y) in enumerate([(-.14, -.18), (-.14, .18), (.14, .18), (.14, -.18)], 1))
# Skydio X2's gear signs before mujoco_menagerie PR #220: same-spin rotors on one side, so yaw moves with roll
X2_OLD_MOTORS = "".join(f'<motor site="s{i}" gear="0 0 1 0 0 {g}" ctrlrange="0 13"/>' for i, g in enumerate([-.0201, .0201, .0201, -.0201], 1))

ERRORS = {
    "no_freejoint": (mjcf(BODY.format("a", ""), BODY.format("b", "")),
                     r"has no free joint \(a simulator adds it at run time\?\): give base_link, .*\(top-level bodies: 'a', 'b'\)"),
    "two_freejoints": (mjcf(BODY.format("a", "<freejoint/>"), BODY.format("b", "<freejoint/>")),
                       r"has 2 free joints \(on bodies 'a', 'b'\): give base_link, the vehicle's body \(the others are left out\)"),
    "ball_joint": (mjcf(BODY.format("a", "<freejoint/>" + BODY.format("b", '<joint name="j" type="ball"/>'))),
                   r"joint 'j' on body 'b': ball joints are not supported"),
    "two_joints": (mjcf(BODY.format("a", "<freejoint/>" + BODY.format("b", '<joint name="j1" axis="1 0 0"/><joint name="j2" axis="0 1 0"/>'))),
                   r"body 'b' has 2 joints \('j1', 'j2'\); one joint per body"),
    "massless_moving_body": (mjcf(BODY.format("a", '<freejoint/><body name="b"><joint name="j"/></body>')),
                             r"MuJoCo cannot compile it: Error: mass and inertia of moving bodies"),
    "armature": (mjcf(BODY.format("a", "<freejoint/>" + BODY.format("b", '<joint name="j" armature="0.01"/>'))),
                 r"joint 'j' on body 'b': armature is not supported"),
    "spring": (mjcf(BODY.format("a", "<freejoint/>" + BODY.format("b", '<joint name="j" stiffness="2"/>'))),
               r"joint 'j' on body 'b': joint stiffness \(a spring\) is not supported"),
    "not_xml": ("<mujoco><worldbody>", r"not well-formed XML"),
}


THRUSTER_PROBLEMS = {
    "thruster_on_the_arm": (mjcf(BODY.format("a", "<freejoint/>" + BODY.format("b", '<joint name="j" axis="1 0 0"/><site name="s"/>')),
                                 actuators='<motor site="s" gear="0 0 1 0 0 0.01" ctrlrange="0 5" name="t"/>'),
                            r"actuator 't' on site 's': the site moves with joint 'j'; thrusters must be fixed to the base"),
    "thruster_without_ctrlrange": (mjcf(BODY.format("a", '<freejoint/><site name="s"/>'),
                                        actuators='<motor site="s" gear="0 0 1 0 0 0.01" name="t"/>'),
                                   r"actuator 't' on site 's': a thruster needs a ctrlrange"),
    "reversible_thruster": (mjcf(BODY.format("a", '<freejoint/><site name="s"/>'),
                                 actuators='<motor site="s" gear="0 0 1 0 0 0.01" ctrlrange="-1 5" name="t"/>'),
                            r"actuator 't' on site 's': the thrust range -1..5 N goes below zero"),
    "rotors_coupled": (mjcf(BODY.format("a", "<freejoint/>" + X2_SITES), actuators=X2_OLD_MOTORS),
                       r"the site thrusters .* make no usable layout: the layout cannot produce lift, roll, pitch and yaw"),
}


@pytest.mark.parametrize("case", sorted(THRUSTER_PROBLEMS))
def test_actuators_that_are_not_thrusters_leave_the_rigid_bodies_loadable(tmp_path, case):
    """The model loads without rotors; the reason is a note, and the error of a scenario that asks
    for the model's own rotors."""
    text, pattern = THRUSTER_PROBLEMS[case]
    path = tmp_path / f"{case}.xml"
    path.write_text(text)
    model = load_mjcf(path)
    assert model.rotors is None and len(model.notes) == 1
    assert re.match(f"^{path}: {pattern}", model.notes[0]), model.notes[0]
    assert model.notes[0].endswith("the file's actuators are left out (no model.rotors)")


@pytest.mark.parametrize("case", sorted(ERRORS))
def test_bad_mjcf_gets_a_named_error(tmp_path, case):
    text, pattern = ERRORS[case]
    path = tmp_path / f"{case}.xml"
    path.write_text(text)
    with pytest.raises(ModelError, match=f"^{path}: {pattern}"):
        load_mjcf(path)
    with pytest.raises(ModelError, match=f"^{path}: {pattern}"):
        load_model(path)


def test_wrong_kind_of_file_is_named(tmp_path):
    with pytest.raises(ModelError, match=r"quad_x2.xml: this is an MJCF \(MuJoCo\) file; use load_mjcf or load_model"):
        load_urdf(MJCF / "quad_x2.xml")
    with pytest.raises(ModelError, match=r"chain4.urdf: root element <robot> is not <mujoco>: .*use load_urdf or load_model"):
        load_mjcf(DATA / "chain4.urdf")
    (tmp_path / "x.xml").write_text("<sdf/>")
    with pytest.raises(ModelError, match=r"x.xml: root element <sdf> is neither <robot> \(URDF\) nor <mujoco> \(MJCF\)"):
        load_model(tmp_path / "x.xml")
    with pytest.raises(ModelError, match=r"missing.xml: file not found"):
        load_mjcf(tmp_path / "missing.xml")
    with pytest.raises(ModelError, match=r"missing.xml: file not found"):
        load_model(tmp_path / "missing.xml")


def test_text_and_file_describe_the_same_model():
    from aeromanip.model.mjcf import describe_mjcf

    path = MJCF / "tilted_hex.xml"
    (a, ra, _), (b, rb, _) = describe_mjcf(path), describe_mjcf(path.read_text(), source="hex")
    assert a.source == str(path) and b.source == "hex" and list(a.bodies) == list(b.bodies)
    for name in a.bodies:
        np.testing.assert_array_equal(a.bodies[name].inertia, b.bodies[name].inertia)
    assert [r.position.tolist() for r in ra] == [r.position.tolist() for r in rb]
