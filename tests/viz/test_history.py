"""history.png (Fig. 3): every panel draws the run's own channels, and nothing is NaN."""

import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import aeromanip  # noqa: E402
from aeromanip.viz.history import history_figure, write_history  # noqa: E402

ROOT = Path(__file__).parents[2]


@pytest.fixture(scope="module")
def run():
    exp = aeromanip.build(dataclasses.replace(aeromanip.load_scenario(ROOT / "examples" / "track.toml"), duration=0.5))
    return exp, exp.run()


def test_panels_plot_the_recorded_channels(run):
    exp, res = run
    fig = history_figure(res, exp.model.joint_names, "t")
    lines = {line.get_label(): line for ax in fig.axes for line in ax.get_lines()}
    np.testing.assert_array_equal(lines["CoM x"].get_ydata(), res.data["com_x"])
    np.testing.assert_array_equal(lines["ref z"].get_ydata(), res.data["com_ref_z"])
    np.testing.assert_array_equal(lines["elbow ref"].get_ydata(), res.data["r_ref_elbow"])
    np.testing.assert_array_equal(lines["V"].get_ydata(), np.maximum(res.data["V"], 1e-300))
    for line in lines.values():
        assert np.all(np.isfinite(np.asarray(line.get_ydata(), float))), line.get_label()
    assert all(ax.get_ylabel() for ax in fig.axes if ax.get_lines())


def test_the_figure_is_written_as_png(run, tmp_path):
    exp, res = run
    write_history(res, exp.model.joint_names, tmp_path / "h.png", title="x")
    assert (tmp_path / "h.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
