"""Joints named like channels: a URDF whose joints are named ``x``, ``ref_e`` and ``r_ref_a`` (or
``e`` and ``ref_e``) records, summarizes and sweeps exactly what the same vehicle with plain joint
names does, in distinct columns (``tau[x]`` beside the base torque's ``tau_x``), and no other
joint's columns change their names."""

import numpy as np
import pytest

from aeromanip.experiment import ControllerSpec, InitialSpec, ModelSpec, ReferenceSpec, Scenario, Waypoints, build
from aeromanip.sweep import sweep

LINK = """<link name="{name}"><inertial><origin xyz="{com}"/><mass value="{mass}"/>
  <inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial></link>"""
JOINT = """<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
  <origin xyz="{xyz}"/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="{effort}" velocity="10"/></joint>"""


def arm(names) -> str:
    """A base (2 kg) carrying a 3-joint arm whose joints are ``names``."""
    links = [LINK.format(name="base", com="0 0 0", mass=2.0, i=0.02)]
    links += [LINK.format(name=f"l{k}", com="0.05 0 0", mass=0.1, i=1e-4) for k in range(3)]
    joints = [JOINT.format(name=n, parent="base" if k == 0 else f"l{k - 1}", child=f"l{k}", xyz="0 0 -0.05" if k == 0 else "0.1 0 0",
                           axis=("0 1 0", "0 0 1", "0 1 0")[k], effort=(2.0, 3.0, 0.5)[k]) for k, n in enumerate(names)]
    return '<?xml version="1.0"?>\n<robot name="arm">\n' + "\n".join(links + joints) + "\n</robot>\n"


PLAIN, ODD = ("j1", "j2", "j3"), ("x", "ref_e", "r_ref_a")


def scenario(path) -> Scenario:
    return Scenario(duration=0.2, dt=0.002, model=ModelSpec(urdf=str(path)), source="names.toml",
                    controller=ControllerSpec(estimate=("force", "torque")),
                    reference=ReferenceSpec(com=Waypoints((0.0, 0.2), ((0, 0, 0), (0.02, 0.0, 0.01))),
                                            joints=Waypoints((0.0, 0.2), ((0, 0, 0), (0.05, 0.4, 0.1)))))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """(experiment, result) of the arm with plain joint names and with the odd ones."""
    out = []
    for names in (PLAIN, ODD):
        path = tmp_path_factory.mktemp("arm") / "arm.urdf"
        path.write_text(arm(names))
        exp = build(scenario(path))
        out.append((exp, exp.run(InitialSpec(com_offset=(0.02, -0.01, 0.0)))))
    return out


def test_odd_joint_names_get_distinct_columns_and_the_base_keeps_its_own(runs):
    (_, plain), (exp, odd) = runs
    assert len(set(odd.columns)) == len(odd.columns)
    assert {"tau_x", "tau_y", "tau_z", "tau[x]", "r[x]", "r_ref[x]", "rdot[x]", "dtau_x", "dtau[x]"} <= set(odd.columns)
    # a joint whose names clash with nothing keeps them
    assert {"r_ref_e", "r_ref_ref_e", "tau_ref_e", "r_r_ref_a", "r_ref_r_ref_a", "dtau_r_ref_a"} <= set(odd.columns)
    assert exp.controller.estimate_names[3:6] == ["dtau_x", "dtau_y", "dtau_z"] and "dtau[x]" in exp.controller.estimate_names
    rename = dict(zip(PLAIN, ODD))
    by_kind = {(c.kind, rename.get(c.key, c.key)): c.name for c in plain.channels}
    for c in odd.channels:
        if c.name in odd.data:  # the same vehicle: the same numbers under the joints' own names
            np.testing.assert_array_equal(odd.data[c.name], plain.data[by_kind[c.kind, c.key]], err_msg=c.name)
    assert odd.units["tau[x]"] == "N m" and odd.units["tau_x"] == "N m"


def test_odd_joint_names_summarize_and_sweep_as_plain_ones(runs):
    (pexp, plain), (oexp, odd) = runs
    for k, v in plain.summary.items():
        if k == "max_joint_torque_fraction_joint":
            assert odd.summary[k] == dict(zip(PLAIN, ODD))[v]
        elif k == "final_estimates":
            assert list(odd.summary[k].values()) == list(v.values())
        elif k != "wall_time_s":
            assert odd.summary[k] == v, k
    offsets = np.array([[0.02, -0.01, 0.0], [0.0, 0.03, -0.01]])
    a, b = sweep(pexp.scenario, com_offsets=offsets), sweep(oexp.scenario, com_offsets=offsets)
    np.testing.assert_array_equal(b.final_joint_error_rad, a.final_joint_error_rad)
    np.testing.assert_array_equal(b.peak_torque_nm, a.peak_torque_nm)
    # the sweep's joint error is the summary's: ref_e, the joint that moves most, is counted
    np.testing.assert_allclose(b.final_joint_error_rad[0], odd.summary["final_joint_error_rad"], rtol=1e-12)


def test_joints_named_by_each_others_prefix_get_distinct_columns(tmp_path):
    """``e`` and ``ref_e``: ``r_ref_e`` would be both; both joints' quantities are bracketed."""
    path = tmp_path / "arm.urdf"
    path.write_text(arm(("e", "ref_e", "a")))
    loop = build(scenario(path)).loop
    assert len(set(loop.names)) == len(loop.names)
    assert {"r[e]", "r_ref[e]", "r[ref_e]", "r_ref[ref_e]", "r_a", "r_ref_a", "tau_a"} <= set(loop.names)
    assert "r_ref_e" not in loop.names
