"""Results of a closed-loop run: the sampled trajectory, a summary, and their files."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field

import numpy as np

from aeromanip.io import atomic_path
from aeromanip.sim.closed_loop import Trajectory


def rotor_columns(data) -> tuple[list[np.ndarray], str]:
    """Recorded rotor variables ``w_1..w_k`` (speeds) or ``f_1..f_k`` (thrust rotors) and their axis label."""
    prefix, label = ("w", "rotor speed [rad/s]") if "w_1" in data else ("f", "rotor thrust [N]")
    values = []
    while f"{prefix}_{len(values) + 1}" in data:
        values.append(data[f"{prefix}_{len(values) + 1}"])
    return values, label


def strict_json(value):
    """``value`` with every NaN or infinite float replaced by None, as JSON has neither."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(v) for v in value]
    return value


@dataclass
class Result:
    """A run's samples (``data[column]``), the CSV column order, the columns' units and a summary."""

    columns: list[str]
    data: dict[str, np.ndarray]
    summary: dict
    meta: dict = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)

    @classmethod
    def from_trajectory(cls, traj: Trajectory, joints, wall_time: float, meta: dict | None = None,
                        channels=()) -> "Result":
        """Summarize a run; ``joints`` are the model's moving joints (names, effort limits),
        ``channels`` the loop's recorded channels (names and units)."""
        d = traj.data
        joint_names = [j.name for j in joints]
        columns = [c for c in traj.names if not c.startswith(("margin_", "value_")) and c != "saturated"]
        com_err = np.sqrt(sum((d[f"com_{a}"] - d[f"com_ref_{a}"]) ** 2 for a in "xyz"))
        tail = slice(len(com_err) - max(1, len(com_err) // 10), None)  # the last 10 % of the run
        summary = {
            "final_com_error_m": float(com_err[-1]),
            "max_com_error_m": float(com_err.max()),
            "rms_com_error_m": float(np.sqrt(np.mean(com_err**2))),
            "steady_com_error_m": float(com_err[tail].max()),  # the largest over the last 10 %
        }
        if "true_com_x" in d:  # the plant's own CoM, which a CoM the model does not know moves
            true_err = np.sqrt(sum((d[f"true_com_{a}"] - d[f"com_ref_{a}"]) ** 2 for a in "xyz"))
            summary["final_true_com_error_m"] = float(true_err[-1])
            summary["steady_true_com_error_m"] = float(true_err[tail].max())
        if joint_names:
            jerr = np.abs(np.stack([d[f"r_{j}"] - d[f"r_ref_{j}"] for j in joint_names]))
            summary["final_joint_error_rad"] = float(jerr[:, -1].max())
            summary["max_joint_error_rad"] = float(jerr.max())
            summary["rms_joint_error_rad"] = float(np.sqrt(np.mean(jerr**2, axis=1)).max())  # of the worst joint
            summary["steady_joint_error_rad"] = float(jerr[:, tail].max())
            limited = [j for j in joints if np.isfinite(j.effort)]
            if limited:
                frac = {j.name: float(np.abs(d[f"tau_{j.name}"]).max() / j.effort) for j in limited}
                worst = max(frac, key=frac.get)
                summary["max_joint_torque_fraction"] = frac[worst]  # of the description's effort limit
                summary["max_joint_torque_fraction_joint"] = worst
        if "tip_ref_x" in d:
            terr = np.sqrt(sum((d[f"tip_{a}"] - d[f"tip_ref_{a}"]) ** 2 for a in "xyz"))
            summary["final_tip_error_m"] = float(terr[-1])
            summary["max_tip_error_m"] = float(terr.max())
        if "tip_axis_error" in d:
            summary["final_tip_axis_error_rad"] = float(d["tip_axis_error"][-1])
            summary["max_tip_axis_error_rad"] = float(d["tip_axis_error"].max())
        estimates = [c for c in traj.names if c.startswith(("d_", "dtau_"))]
        if estimates:  # N (force on the CoM, world), N m (generalized torques)
            summary["final_estimates"] = {c: float(d[c][-1]) for c in estimates}
        quat = np.stack([d["qw"], d["qx"], d["qy"], d["qz"]])
        # tilt: angle between base z and world z, cos = 1 - 2 (qx^2 + qy^2)
        tilt = np.arccos(np.clip(1 - 2 * (quat[1] ** 2 + quat[2] ** 2), -1, 1))
        summary["peak_tilt_rad"] = float(tilt.max())
        if "saturated" in d:
            summary["saturated_fraction"] = float(np.mean(d["saturated"] > 0))
            first = np.flatnonzero(d["saturated"] > 0)
            summary["first_saturation_s"] = float(d["t"][first[0]]) if first.size else None
            values, label = rotor_columns(d)
            unit = "speed_rad_s" if label.startswith("rotor speed") else "thrust_n"
            summary[f"min_rotor_{unit}"] = float(np.min(values))
            summary[f"max_rotor_{unit}"] = float(np.max(values))
        summary["samples"] = int(len(d["t"]))
        summary["wall_time_s"] = float(wall_time)
        units = {c.name: c.unit for c in channels if c.name in columns}
        return cls(columns, {c: d[c] for c in columns}, summary, dict(meta or {}), units)

    def to_csv(self, path) -> None:
        """Write the trajectory as CSV with a header row; SI units, radians."""
        table = np.column_stack([self.data[c] for c in self.columns])
        with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns)
            w.writerows([[repr(float(v)) for v in row] for row in table])

    def write_summary(self, path) -> None:
        """Write the run's description and summary as strict JSON (null for NaN or infinity)."""
        with atomic_path(path) as tmp:
            tmp.write_text(json.dumps(strict_json({**self.meta, **self.summary}), indent=2, allow_nan=False) + "\n")
