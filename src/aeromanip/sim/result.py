"""Results of a closed-loop run: the sampled trajectory, a summary, and their files."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field

import numpy as np

from aeromanip.io import atomic_path
from aeromanip.sim.channels import NUMERIC, Channel, Samples, Trajectory, com_error, joint_errors, tilt, tip_error, true_com_error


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
    """A run's samples (``data[column]``), the CSV column order, the columns' units, a summary and
    the recorded channels (kind and key of each column, see :mod:`aeromanip.sim.channels`)."""

    columns: list[str]
    data: dict[str, np.ndarray]
    summary: dict
    meta: dict = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    channels: list[Channel] = field(default_factory=list)

    def of_kind(self, *kinds: str) -> list[str]:
        """The columns of the channels of ``kinds`` (see :data:`aeromanip.sim.channels.KINDS`), in record order."""
        return [c.name for c in self.channels if c.kind in kinds and c.name in self.data]

    @classmethod
    def from_trajectory(cls, traj: Trajectory, joints, wall_time: float, meta: dict | None = None,
                        channels=None) -> "Result":
        """Summarize a run; ``joints`` are the model's moving joints (names, effort limits),
        ``channels`` the recorded channels (default the trajectory's)."""
        d = traj.data
        channels = list(traj.channels if channels is None else channels)
        s = Samples(channels, [d[c.name] for c in channels])
        columns = [c.name for c in channels if c.kind not in ("margin", "value", "saturated")]
        com_err = com_error(s, NUMERIC)
        tail = slice(len(com_err) - max(1, len(com_err) // 10), None)  # the last 10 % of the run
        summary = {
            "final_com_error_m": float(com_err[-1]),
            "max_com_error_m": float(com_err.max()),
            "rms_com_error_m": float(np.sqrt(np.mean(com_err**2))),
            "steady_com_error_m": float(com_err[tail].max()),  # the largest over the last 10 %
        }
        true_err = true_com_error(s, NUMERIC)
        if true_err is not None:  # the plant's own CoM, which a CoM the model does not know moves
            summary["final_true_com_error_m"] = float(true_err[-1])
            summary["steady_true_com_error_m"] = float(true_err[tail].max())
        if joints:
            jerr = np.stack(joint_errors(s, NUMERIC))
            summary["final_joint_error_rad"] = float(jerr[:, -1].max())
            summary["max_joint_error_rad"] = float(jerr.max())
            summary["rms_joint_error_rad"] = float(np.sqrt(np.mean(jerr**2, axis=1)).max())  # of the worst joint
            summary["steady_joint_error_rad"] = float(jerr[:, tail].max())
            limited = [j for j in joints if np.isfinite(j.effort)]
            if limited:
                frac = {j.name: float(np.abs(s["joint_tau", j.name]).max() / j.effort) for j in limited}
                worst = max(frac, key=frac.get)
                summary["max_joint_torque_fraction"] = frac[worst]  # of the description's effort limit
                summary["max_joint_torque_fraction_joint"] = worst
        terr = tip_error(s, NUMERIC)
        if terr is not None:
            summary["final_tip_error_m"] = float(terr[-1])
            summary["max_tip_error_m"] = float(terr.max())
        if s.has("tip_axis_error"):
            summary["final_tip_axis_error_rad"] = float(s["tip_axis_error", ""][-1])
            summary["max_tip_axis_error_rad"] = float(s["tip_axis_error", ""].max())
        estimates = [c.name for c in channels if c.kind in ("d", "dtau", "joint_dtau")]
        if estimates:  # N (force on the CoM, world), N m (generalized torques)
            summary["final_estimates"] = {c: float(d[c][-1]) for c in estimates}
        summary["peak_tilt_rad"] = float(tilt(s, NUMERIC).max())
        if s.has("saturated"):
            saturated = s["saturated", ""]
            summary["saturated_fraction"] = float(np.mean(saturated > 0))
            first = np.flatnonzero(saturated > 0)
            summary["first_saturation_s"] = float(d["t"][first[0]]) if first.size else None
            rotors = [c for c in channels if c.kind == "rotor"]
            unit = "speed_rad_s" if rotors[0].unit == "rad/s" else "thrust_n"
            values = [d[c.name] for c in rotors]
            summary[f"min_rotor_{unit}"] = float(np.min(values))
            summary[f"max_rotor_{unit}"] = float(np.max(values))
        summary["samples"] = int(len(d["t"]))
        summary["wall_time_s"] = float(wall_time)
        units = {c.name: c.unit for c in channels if c.name in columns}
        return cls(columns, {c: d[c] for c in columns}, summary, dict(meta or {}), units, channels)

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
