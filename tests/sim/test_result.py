"""Result: the summary is computed from the channels it summarizes, and files are strict."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import aeromanip

ROOT = Path(__file__).parents[2]


@pytest.fixture(scope="module")
def result():
    return aeromanip.simulate(dataclasses.replace(aeromanip.load_scenario(ROOT / "examples" / "track.toml"), duration=0.5))


def test_summary_is_the_channels_summarized(result):
    d, s = result.data, result.summary
    err = np.linalg.norm(np.stack([d[f"com_{a}"] - d[f"com_ref_{a}"] for a in "xyz"]), axis=0)
    assert s["final_com_error_m"] == err[-1] and s["max_com_error_m"] == err.max()
    jerr = np.abs(np.stack([d["r_shoulder"] - d["r_ref_shoulder"], d["r_elbow"] - d["r_ref_elbow"]]))
    assert s["final_joint_error_rad"] == jerr[:, -1].max() and s["max_joint_error_rad"] == jerr.max()
    assert s["samples"] == len(d["t"]) == 501


def test_csv_and_summary_files(result, tmp_path):
    result.to_csv(tmp_path / "t.csv")
    rows = (tmp_path / "t.csv").read_text().splitlines()
    assert rows[0].split(",") == result.columns and len(rows) == 502
    back = np.array([float(v) for v in rows[-1].split(",")])
    np.testing.assert_array_equal(back, [result.data[c][-1] for c in result.columns])  # repr: round trip
    odd = dataclasses.replace(result, summary={**result.summary, "odd": float("nan")})  # the shared fixture untouched
    odd.write_summary(tmp_path / "s.json")
    summary = json.loads((tmp_path / "s.json").read_text(), parse_constant=lambda c: pytest.fail(f"non-strict {c}"))
    assert summary["odd"] is None and summary["controller"] == "geometric"
