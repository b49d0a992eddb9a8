"""Shared helpers of the reliability tests."""

from pathlib import Path

import pytest

EXAMPLE = Path(__file__).parents[2] / "examples" / "track.toml"


@pytest.fixture
def short_track(tmp_path):
    """A function ``duration -> path`` of examples/track.toml shortened to ``duration`` seconds
    (waypoint times scaled alike), written to tmp_path."""

    def make(duration: float) -> Path:
        text = EXAMPLE.read_text()
        for old, new in [("duration = 4.0", f"duration = {duration}"),
                         ("com_times = [0.0, 2.0, 4.0]", f"com_times = [0.0, {duration / 2}, {duration}]"),
                         ("yaw_times = [0.0, 4.0]", f"yaw_times = [0.0, {duration}]"),
                         ("joint_times = [0.0, 4.0]", f"joint_times = [0.0, {duration}]")]:
            assert old in text, old
            text = text.replace(old, new)
        path = tmp_path / "short.toml"
        path.write_text(text)
        return path

    return make
