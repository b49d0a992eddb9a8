"""Visual geometry kept by the descriptions (drawing only): URDF primitives, meshes and colours,
and MJCF geoms as MuJoCo compiles them."""

from pathlib import Path

import numpy as np
import pytest

import aeromanip
from aeromanip.model.presets import hexrotor_arm

DATA = Path(__file__).resolve().parents[1] / "data" / "replay"


def test_urdf_visuals_primitives_meshes_and_colours():
    hexa = hexrotor_arm().description.visuals
    assert [(v.link, v.kind) for v in hexa] == [("base", "cylinder"), ("link1", "cylinder"), ("link2", "cylinder"),
                                               ("tip", "sphere")]
    assert hexa[1].size == (0.01, 0.3) and hexa[1].pose[2, 3] == pytest.approx(-0.15)
    body, rod, end = aeromanip.load_urdf(DATA / "urdf" / "cube_arm.urdf").description.visuals
    assert body.mesh == DATA / "meshes" / "cube.stl"  # package://replay/... found upwards
    assert rod.mesh.resolve() == DATA / "meshes" / "cube_ascii.stl"  # relative to the URDF's folder
    assert body.size == (0.4, 0.4, 0.08) and body.rgba == (0.2, 0.4, 0.8, 1.0)  # colour of a named material
    assert rod.rgba is None and end.kind == "box" and end.rgba == (0.9, 0.5, 0.1, 1.0)


def test_mjcf_visuals_from_the_compiled_model():
    mesh, capsule = aeromanip.load_mjcf(DATA / "mjcf" / "cube.xml").description.visuals  # not the group-3 box
    world = mesh.vertices @ mesh.pose[:3, :3].T + mesh.pose[:3, 3]
    np.testing.assert_allclose(world.max(0) - world.min(0), [0.4, 0.4, 0.08], atol=1e-9)
    assert len(mesh.faces) == 12 and mesh.rgba == pytest.approx((0.2, 0.4, 0.8, 1.0))
    assert capsule.kind == "capsule" and capsule.size == pytest.approx((0.01, 0.2))
