"""Results of a closed-loop run: the sampled trajectory, a summary, and their files."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aeromanip.sim.closed_loop import Trajectory


@dataclass
class Result:
    """A run's samples (``data[column]``), the CSV column order and a summary dict."""

    columns: list[str]
    data: dict[str, np.ndarray]
    summary: dict
    meta: dict = field(default_factory=dict)

    @classmethod
    def from_trajectory(cls, traj: Trajectory, joint_names, wall_time: float, meta: dict | None = None) -> "Result":
        d = traj.data
        columns = [c for c in traj.names if not c.startswith(("margin_", "value_")) and c != "saturated"]
        com_err = np.sqrt(sum((d[f"com_{a}"] - d[f"com_ref_{a}"]) ** 2 for a in "xyz"))
        summary = {
            "final_com_error_m": float(com_err[-1]),
            "max_com_error_m": float(com_err.max()),
        }
        if joint_names:
            jerr = np.abs(np.stack([d[f"r_{j}"] - d[f"r_ref_{j}"] for j in joint_names]))
            summary["final_joint_error_rad"] = float(jerr[:, -1].max())
            summary["max_joint_error_rad"] = float(jerr.max())
        if "tip_ref_x" in d:
            terr = np.sqrt(sum((d[f"tip_{a}"] - d[f"tip_ref_{a}"]) ** 2 for a in "xyz"))
            summary["final_tip_error_m"] = float(terr[-1])
            summary["max_tip_error_m"] = float(terr.max())
        quat = np.stack([d["qw"], d["qx"], d["qy"], d["qz"]])
        # tilt: angle between base z and world z, cos = 1 - 2 (qx^2 + qy^2)
        tilt = np.arccos(np.clip(1 - 2 * (quat[1] ** 2 + quat[2] ** 2), -1, 1))
        summary["peak_tilt_rad"] = float(tilt.max())
        if "saturated" in d:
            summary["saturated_fraction"] = float(np.mean(d["saturated"] > 0))
            first = np.flatnonzero(d["saturated"] > 0)
            summary["first_saturation_s"] = float(d["t"][first[0]]) if first.size else None
            var, key = ("w", "rotor_speed_rad_s") if "w_1" in d else ("thrust", "rotor_thrust_n")
            k = 1
            values = []
            while f"{var}_{k}" in d:
                values.append(d[f"{var}_{k}"])
                k += 1
            summary[f"min_{key}"] = float(np.min(values))
            summary[f"max_{key}"] = float(np.max(values))
        summary["samples"] = int(len(d["t"]))
        summary["wall_time_s"] = float(wall_time)
        return cls(columns, {c: d[c] for c in columns}, summary, dict(meta or {}))

    def to_csv(self, path) -> None:
        """Write the trajectory as CSV with a header row; SI units, radians."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        table = np.column_stack([self.data[c] for c in self.columns])
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns)
            w.writerows([[repr(float(v)) for v in row] for row in table])

    def write_summary(self, path) -> None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({**self.meta, **self.summary}, indent=2) + "\n")
