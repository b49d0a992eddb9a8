"""frames.png (Fig. 2) and the GIF: the vehicle drawn where the run put it."""

import dataclasses

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

import aeromanip  # noqa: E402
from aeromanip.experiment import shipped_scenario  # noqa: E402
from aeromanip.viz.frames import reach_clearance, vehicle_pose, write_animation, write_frames  # noqa: E402


def test_vehicle_poses_are_the_recorded_base_and_the_figures_are_written(tmp_path):
    exp = aeromanip.build(dataclasses.replace(aeromanip.load_scenario(shipped_scenario("reach")), duration=0.4))
    res = exp.run()
    for k in (0, 200, len(res.data["t"]) - 1):
        p0, R, r = vehicle_pose(exp.model, res, k)
        np.testing.assert_allclose(p0, [res.data[f"p0_{a}"][k] for a in "xyz"], atol=1e-12)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        tip = p0 + R @ exp.model.frame_pose("tip", r)[:3, 3]
        np.testing.assert_allclose(tip, [res.data[f"tip_{a}"][k] for a in "xyz"], atol=1e-12)
    write_frames(exp.model, res, tmp_path / "f.png", count=3)
    calls = []
    write_animation(exp.model, res, tmp_path / "a.gif", fps=5, progress=lambda i, n: calls.append((i, n)))
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG" and (tmp_path / "a.gif").read_bytes()[:3] == b"GIF"
    assert calls and calls[-1][0] == calls[-1][1]  # the last frame reported
    assert np.isfinite(reach_clearance(exp.model, res))
