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


def test_the_gif_is_what_full_redraws_of_each_frame_give(tmp_path):
    """write_animation draws the still axes once and the vehicle on them per frame; each frame is
    pixel for pixel the one matplotlib's own animation (a full 3-D redraw per frame) gives."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from PIL import Image, ImageSequence

    from aeromanip.viz.frames import _paths, _setup, draw_vehicle

    exp = aeromanip.build(dataclasses.replace(aeromanip.load_scenario(shipped_scenario("reach")), duration=0.4))
    res = exp.run()
    write_animation(exp.model, res, tmp_path / "fast.gif", fps=5)
    t = res.data["t"]
    ks = np.searchsorted(t, np.arange(t[0], t[-1] + 1e-12, 1 / 5)).clip(0, len(t) - 1)
    fig = plt.figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot(projection="3d")
    _setup(ax, res)
    _paths(ax, res)
    ax.legend(loc="upper left", fontsize=7)
    label, drawn = ax.text2D(0.02, 0.02, "", transform=ax.transAxes), []

    def frame(i):
        for a in drawn:
            a.remove()
        drawn[:] = draw_vehicle(ax, exp.model, *vehicle_pose(exp.model, res, ks[i]))
        label.set_text(f"t = {t[ks[i]]:.2f} s")
        return drawn

    FuncAnimation(fig, frame, frames=len(ks), blit=False).save(tmp_path / "full.gif", writer=PillowWriter(fps=5))
    plt.close(fig)
    fast, full = ([np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(Image.open(tmp_path / name))]
                  for name in ("fast.gif", "full.gif"))
    assert len(fast) == len(full) == len(ks) >= 3
    for a, b in zip(fast, full):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(fast[0], fast[-1])  # the vehicle moved
