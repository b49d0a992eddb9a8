"""Monte-Carlo sweeps: many closed-loop runs of one scenario from different initial offsets.

The scenario's compiled loop (see :mod:`aeromanip.compiled`) is mapped over the runs on all
cores by CasADi; each run reports its errors, not its samples, so memory stays bounded.
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass

import numpy as np

from aeromanip.errors import ArgumentError, numbers
from aeromanip.experiment import Scenario, build
from aeromanip.io import atomic_path


@dataclass
class SweepResult:
    """Per-run offsets and outcomes of :func:`sweep` (arrays over runs; SI units, radians)."""

    com_offsets: np.ndarray
    rpy_offsets: np.ndarray
    joint_offsets: np.ndarray
    final_com_error_m: np.ndarray
    max_com_error_m: np.ndarray
    final_joint_error_rad: np.ndarray
    final_tip_error_m: np.ndarray | None
    stop_time_s: np.ndarray  # NaN where the run was not stopped by a run-time check
    stop_check: list  # name of the check that stopped each run, or ""
    wall_time_s: float

    @property
    def stopped(self) -> np.ndarray:
        return ~np.isnan(self.stop_time_s)

    def to_csv(self, path) -> None:
        """Write one row per run: offsets, errors, stop time (nan if not stopped) and check."""
        cols = {f"com_offset_{a}": self.com_offsets[:, i] for i, a in enumerate("xyz")}
        cols |= {f"rpy_offset_{a}": self.rpy_offsets[:, i] for i, a in enumerate("xyz")}
        cols |= {f"joint_offset_{i + 1}": self.joint_offsets[:, i] for i in range(self.joint_offsets.shape[1])}
        cols |= {"final_com_error_m": self.final_com_error_m, "max_com_error_m": self.max_com_error_m,
                 "final_joint_error_rad": self.final_joint_error_rad}
        if self.final_tip_error_m is not None:
            cols["final_tip_error_m"] = self.final_tip_error_m
        cols["stop_time_s"] = self.stop_time_s
        with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([*cols, "stop_check"])
            for k in range(len(self.stop_check)):
                w.writerow([repr(float(v[k])) for v in cols.values()] + [self.stop_check[k]])


def _offsets(value, runs: int, width: int, name: str) -> np.ndarray:
    if value is None:
        return np.zeros((runs, width))
    a = numbers(value, name)
    if a.ndim == 1:
        a = np.tile(a, (runs, 1))
    if a.shape != (runs, width):
        raise ArgumentError(f"{name}: expected {runs} rows of {width} finite numbers, got shape {a.shape}")
    return a


def sweep(scenario: Scenario, com_offsets=None, rpy_offsets=None, joint_offsets=None, reference_values=None,
          chunk: int = 64) -> SweepResult:
    """Run ``scenario`` from each row of the given offsets (P x 3, P x 3, P x n; one row
    broadcasts; None keeps the scenario's [initial] offsets) and, optionally, with each row of
    ``reference_values`` (P x len(reference.values), e.g. rows of
    ``build(scenario).reference.values_with(tip=...)``: other waypoints at the same times); all
    else as in the scenario. One compiled loop serves every run, mapped over all cores in batches
    of ``chunk`` runs."""
    t0 = time.perf_counter()
    exp = build(scenario)
    model, ref, loop = exp.model, exp.reference, exp.loop
    given = [np.asarray(v) for v in (com_offsets, rpy_offsets, joint_offsets, reference_values) if v is not None and np.ndim(v) == 2]
    runs = given[0].shape[0] if given else 1
    own = exp.offsets(scenario.initial)
    dc = _offsets(own[0] if com_offsets is None else com_offsets, runs, 3, "com_offsets")
    drpy = _offsets(own[1] if rpy_offsets is None else rpy_offsets, runs, 3, "rpy_offsets")
    dr = _offsets(own[2] if joint_offsets is None else joint_offsets, runs, model.n, "joint_offsets")
    refs = _offsets(ref.values if reference_values is None else reference_values, runs, ref.values.size, "reference_values")
    x0 = np.array(exp.initial_state_fn.map(runs)(dc.T, drpy.T, dr.T, refs.T)).T
    col = {k: i for i, k in enumerate(loop.names)}
    out = {k: np.empty(runs) for k in ("fce", "mce", "fje", "fte", "stop")}
    stop_check = [""] * runs
    for a in range(0, runs, chunk):
        b = min(runs, a + chunk)
        rec = loop.run_batch([loop.loop_state(x0[i], refs[i]) for i in range(a, b)], scenario.duration)
        com_err = np.sqrt(sum((rec[:, col[f"com_{k}"]] - rec[:, col[f"com_ref_{k}"]]) ** 2 for k in "xyz"))
        out["fce"][a:b], out["mce"][a:b] = com_err[:, -1], com_err.max(axis=1)
        jerr = [np.abs(rec[:, col[f"r_{j}"]] - rec[:, col[f"r_ref_{j}"]])[:, -1] for j in model.joint_names]
        out["fje"][a:b] = np.max(jerr, axis=0) if jerr else 0.0
        if "tip_ref_x" in col:
            out["fte"][a:b] = np.sqrt(sum((rec[:, col[f"tip_{k}"]] - rec[:, col[f"tip_ref_{k}"]])[:, -1] ** 2 for k in "xyz"))
        for i in range(b - a):
            first = loop.first_failed_check({k: rec[i, j] for k, j in col.items()})
            stop_check[a + i] = "" if first is None else first[1].name
            out["stop"][a + i] = np.nan if first is None else rec[i, col["t"], first[0]]
    return SweepResult(dc, drpy, dr, out["fce"], out["mce"], out["fje"], out["fte"] if "tip_ref_x" in col else None,
                       out["stop"], stop_check, time.perf_counter() - t0)
