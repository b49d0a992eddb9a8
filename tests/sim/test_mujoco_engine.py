"""The MuJoCo engine's plant (issue 21): MuJoCo's model of the file as published, with the
description's lumped masses written into it, flies the same vehicle as the aeromanip engine."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

import aeromanip
from aeromanip.model.description import ModelError
from aeromanip.sim.mujoco_engine import POINT_MASS, mujoco_model

DATA = Path(__file__).parents[1] / "data"
SCENARIO = """
duration = 1.5
dt = 0.001
[model]
{kind} = "{path}"
[reference]
com_times = [0.2, 1.2]
com_points = [[0, 0, 0], [0.2, -0.1, 0.1]]
[initial]
com_offset = [0.02, -0.01, 0.01]
[plant]
engine = "mujoco"
"""


def mass_matrix(m, jq, jv, r):
    """MuJoCo's mass matrix at joint angles r, base at rest at the identity, in our order (omega0, v0, r_dot)."""
    d = mujoco.MjData(m)
    d.qpos[3:7], d.qpos[jq] = [1, 0, 0, 0], r
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    dofs = np.r_[3:6, 0:3, jv]
    return M[np.ix_(dofs, dofs)]


def fly(tmp_path, path):
    toml = tmp_path / "s.toml"
    toml.write_text(SCENARIO.format(kind="mjcf" if path.suffix == ".xml" else "urdf", path=path))
    return aeromanip.simulate(aeromanip.load_scenario(toml)).summary


def test_masses_from_geoms_are_kept(tmp_path):
    """0.5 kg of the 1.5 kg come from a geom (inertiafromgeom): the engine's plant weighs 1.5 kg
    (it flew at 1.0 kg, geoms deleted) and its mass matrix is MuJoCo's own model of the file's."""
    path = DATA / "mjcf" / "geom_mass.xml"
    model = aeromanip.load_mjcf(path)
    m, jq, jv = mujoco_model(model.description, model.gravity, 1e-3, False)
    assert model.total_mass == pytest.approx(1.5, rel=1e-15)
    assert m.body_subtreemass[1] == pytest.approx(1.5, rel=1e-15)
    own = mujoco.MjModel.from_xml_path(str(path))  # with its geoms
    r = np.array([0.7])
    ref = mass_matrix(own, jq, jv, r)
    np.testing.assert_allclose(mass_matrix(m, jq, jv, r), ref, rtol=0, atol=1e-15 * np.abs(ref).max())
    assert fly(tmp_path, path)["final_com_error_m"] < 1e-3


def test_point_masses_and_massless_links_on_joints_fly(tmp_path):
    """A point mass on a joint gets MuJoCo's tiny inertia, a massless link on a joint a tiny mass:
    the plant weighs the description's mass plus POINT_MASS and has its mass matrix to 1e-11."""
    path = DATA / "point_masses.urdf"
    model = aeromanip.load_urdf(path)
    m, jq, jv = mujoco_model(model.description, model.gravity, 1e-3, False)
    assert abs(m.body_subtreemass[1] - model.total_mass - POINT_MASS) <= 1e-15
    for r in ([0.0, 0.0], [0.4, -1.1]):
        ours = model.mass_matrix(np.array(r))
        np.testing.assert_allclose(mass_matrix(m, jq, jv, r), ours, rtol=0, atol=1e-11 * np.abs(ours).max())
    assert fly(tmp_path, path)["final_com_error_m"] < 1e-3


def test_a_base_fixed_below_another_body_is_refused_by_name(tmp_path):
    urdf = tmp_path / "fixed.urdf"
    urdf.write_text((DATA / "point_masses.urdf").read_text().replace(
        '<link name="base">', '<link name="frame"><inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" '
        'ixy="0" ixz="0" iyz="0"/></inertial></link>\n  <joint name="mount" type="fixed"><parent link="frame"/>'
        '<child link="base"/></joint>\n  <link name="base">'))
    model = aeromanip.load_urdf(urdf, base_link="base")
    with pytest.raises(ModelError, match=r"fixed.urdf: the MuJoCo engine needs the base 'base' to be a child of the "
                                         r"world \(it is fixed to body 'frame'\)"):
        mujoco_model(model.description, model.gravity, 1e-3, False)
