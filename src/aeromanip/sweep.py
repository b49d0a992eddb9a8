"""Monte-Carlo sweeps: many closed-loop runs of one scenario from different initial offsets.

The scenario's compiled loop (see :mod:`aeromanip.compiled`) is mapped over batches of runs:
in this process on all cores by CasADi, or on the workers of a Dask cluster, one batch per task.
Each run reports its outcomes, folded inside the compiled loop
(:meth:`aeromanip.sim.closed_loop.ClosedLoop.run_outcomes`), not its samples, so memory stays
bounded; full trajectories only of the runs asked for. A run's outcome does not depend on where or
in which batch it ran.
"""

from __future__ import annotations

import csv
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from aeromanip.errors import ArgumentError, numbers
from aeromanip.experiment import Scenario, build
from aeromanip.io import atomic_path
from aeromanip.sim.closed_loop import Trajectory

#: default settling tolerances: attitude and joint errors (rad), CoM error (m)
SETTLE = (0.01, 0.01)
_BUILD_LOCK = threading.Lock()  # one build per worker process, whatever its thread count


@dataclass
class SweepResult:
    """Per-run offsets and outcomes of :func:`sweep` (arrays over runs; SI units, radians)."""

    com_offsets: np.ndarray
    rpy_offsets: np.ndarray
    joint_offsets: np.ndarray
    omega_offsets: np.ndarray  # initial base angular velocity, rad/s, base frame
    final_com_error_m: np.ndarray
    max_com_error_m: np.ndarray
    final_joint_error_rad: np.ndarray
    final_tip_error_m: np.ndarray | None
    final_attitude_error_rad: np.ndarray  # angle of R_d^T R at the end
    peak_torque_nm: np.ndarray  # largest |tau_R| (base torque) along the run, N m
    settle_time_s: np.ndarray  # start of the final stretch within the settling tolerances; NaN if none or stopped
    stop_time_s: np.ndarray  # NaN where the run was not stopped by a run-time check
    stop_check: list  # name of the check that stopped each run, or ""
    wall_time_s: float
    trajectories: dict = field(default_factory=dict)  # run index -> its Trajectory, for the runs asked for

    @property
    def stopped(self) -> np.ndarray:
        return ~np.isnan(self.stop_time_s)

    @property
    def settled(self) -> np.ndarray:
        """Runs that ended within the settling tolerances without a failed check."""
        return ~np.isnan(self.settle_time_s)

    def to_csv(self, path) -> None:
        """Write one row per run: offsets, errors, settling and stop time (nan if none) and check."""
        cols = {f"com_offset_{a}": self.com_offsets[:, i] for i, a in enumerate("xyz")}
        cols |= {f"rpy_offset_{a}": self.rpy_offsets[:, i] for i, a in enumerate("xyz")}
        cols |= {f"joint_offset_{i + 1}": self.joint_offsets[:, i] for i in range(self.joint_offsets.shape[1])}
        cols |= {f"omega_offset_{a}": self.omega_offsets[:, i] for i, a in enumerate("xyz")}
        cols |= {"final_com_error_m": self.final_com_error_m, "max_com_error_m": self.max_com_error_m,
                 "final_joint_error_rad": self.final_joint_error_rad}
        if self.final_tip_error_m is not None:
            cols["final_tip_error_m"] = self.final_tip_error_m
        cols |= {"final_attitude_error_rad": self.final_attitude_error_rad, "peak_torque_nm": self.peak_torque_nm,
                 "settle_time_s": self.settle_time_s, "stop_time_s": self.stop_time_s}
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


def _outcomes(scenario: Scenario, X0s: np.ndarray, refs: np.ndarray, settle: tuple[float, float],
              threads: int | None) -> dict:
    """Outcomes of the runs from loop states ``X0s`` with waypoint values ``refs`` (rows), as
    :meth:`ClosedLoop.run_outcomes` gives them (keyed by SweepResult field). Runs on a Dask worker as is."""
    with _BUILD_LOCK:
        exp = build(scenario)
    with np.errstate(over="ignore", invalid="ignore"):  # a diverging run's samples may overflow
        return exp.loop.run_outcomes(X0s, scenario.duration, settle, threads, refs)


def _client(scheduler):
    """(distributed.Client or None, whether we opened it) for ``scheduler``."""
    if scheduler is None or scheduler == "threads":
        return None, False
    try:
        from distributed import Client
    except ImportError:
        raise ArgumentError("scheduler: Dask is not installed (pip install 'aeromanip[dask]')") from None
    if isinstance(scheduler, Client):
        return scheduler, False
    if not isinstance(scheduler, str):
        raise ArgumentError(f"scheduler: expected None, 'threads', a scheduler address or a distributed.Client, "
                         f"got {type(scheduler).__name__}")
    try:
        return Client(scheduler, timeout="10s"), True
    except (OSError, TimeoutError, ValueError) as e:
        raise ArgumentError(f"scheduler: cannot connect to the Dask scheduler at {scheduler!r} ({e})") from None


def _run_batches(scenario: Scenario, X0s: np.ndarray, refs: np.ndarray, chunk: int, settle, scheduler, progress) -> list[dict]:
    """Outcomes of the batches of ``chunk`` runs, in order: here (threads) or on a Dask cluster."""
    batches = [(X0s[a : a + chunk], refs[a : a + chunk]) for a in range(0, len(X0s), chunk)]
    done = 0

    def advance(part):
        nonlocal done
        done += len(part["stop_check"])
        if progress is not None:
            progress(done, len(X0s))

    client, opened = _client(scheduler)
    if client is None:
        parts = []
        for b, r in batches:
            parts.append(_outcomes(scenario, b, r, settle, None))
            advance(parts[-1])
        return parts
    try:
        from distributed import as_completed

        # the scheduler runs the tasks of a lost worker again on the others; pure=False keeps equal
        # batches apart; threads=1: Dask runs one batch per worker thread
        futures = [client.submit(_outcomes, scenario, b, r, settle, 1, pure=False) for b, r in batches]
        index = {f.key: i for i, f in enumerate(futures)}
        parts = [None] * len(batches)
        for f in as_completed(futures):
            parts[index[f.key]] = f.result()
            advance(parts[index[f.key]])
        return parts
    finally:
        if opened:
            client.close()


def sweep(scenario: Scenario, com_offsets=None, rpy_offsets=None, joint_offsets=None, reference_values=None,
          omega_offsets=None, chunk: int = 64, scheduler=None, progress=None, settle=SETTLE,
          trajectories=()) -> SweepResult:
    """Run ``scenario`` from each row of the given offsets (P x 3, P x 3, P x n; one row
    broadcasts; None keeps the scenario's [initial] offsets), optionally with an initial base
    angular velocity ``omega_offsets`` (P x 3, rad/s, base frame; the base origin then moves so
    that the system CoM starts at rest) and with each row of ``reference_values``
    (P x len(reference.values), e.g. rows of ``build(scenario).reference.values_with(tip=...)``:
    other waypoints at the same times); all else as in the scenario.

    One compiled loop serves every run, called once per batch of ``chunk`` runs: with
    ``scheduler`` None or "threads" in this process on all cores; with a Dask scheduler address or
    a ``distributed.Client`` one batch per task on the cluster's workers (each builds the loop once
    and loads it from the compile cache), results gathered in order and identical to the local
    ones; batches of a worker lost mid-sweep are run again elsewhere. ``progress(done, total)`` is
    called as batches finish. ``settle`` = (attitude and joint tolerance in rad, CoM tolerance in
    m) defines ``settle_time_s``. The runs keep no samples; ``trajectories`` (run indices) asks
    for the full trajectories of some, flown again here afterwards (``SweepResult.trajectories``)."""
    t0 = time.perf_counter()
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ArgumentError(f"chunk: expected a positive whole number of runs, got {chunk!r}")
    if np.shape(settle) != (2,) or not all(np.isfinite(settle)) or min(settle) <= 0:
        raise ArgumentError(f"settle: expected two positive tolerances (rad, m), got {settle!r}")
    exp = build(scenario)
    model, ref, loop = exp.model, exp.reference, exp.loop
    given = [np.asarray(v) for v in (com_offsets, rpy_offsets, joint_offsets, reference_values, omega_offsets)
             if v is not None and np.ndim(v) == 2]
    runs = given[0].shape[0] if given else 1
    own = exp.offsets(scenario.initial)
    dc = _offsets(own[0] if com_offsets is None else com_offsets, runs, 3, "com_offsets")
    drpy = _offsets(own[1] if rpy_offsets is None else rpy_offsets, runs, 3, "rpy_offsets")
    dr = _offsets(own[2] if joint_offsets is None else joint_offsets, runs, model.n, "joint_offsets")
    omega = _offsets(omega_offsets, runs, 3, "omega_offsets")
    refs = _offsets(ref.values if reference_values is None else reference_values, runs, ref.values.size, "reference_values")
    x0 = np.array(exp.initial_state_fn.map(runs)(dc.T, drpy.T, dr.T, refs.T)).T
    if omega_offsets is not None:
        n = model.n
        c = np.array(model.f_com.map(runs)(x0[:, 12 : 12 + n].T)).T  # CoM in the base frame, m
        x0[:, 12 + n : 15 + n], x0[:, 15 + n : 18 + n] = omega, -np.cross(omega, c)  # CoM velocity v0 + w x c = 0
    bad = [k for k in trajectories if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k < runs]
    if bad:
        raise ArgumentError(f"trajectories: expected run indices in 0..{runs - 1}, got {bad[0]!r}")
    keep = sorted({int(k) for k in trajectories})
    X0s = np.array([loop.loop_state(x0[i]) for i in range(runs)])
    parts = _run_batches(scenario, X0s, refs, int(chunk), tuple(float(s) for s in settle), scheduler, progress)
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0] if k not in ("stop_check", "final_tip_error_m")}
    tip = np.concatenate([p["final_tip_error_m"] for p in parts]) if parts[0]["final_tip_error_m"] is not None else None
    kept = {}
    if keep:
        with np.errstate(over="ignore", invalid="ignore"):
            rec = loop.run_batch(X0s[keep], scenario.duration, reference_values=refs[keep])
        kept = {k: Trajectory(loop.names, dict(zip(loop.names, r))) for k, r in zip(keep, rec)}
    return SweepResult(dc, drpy, dr, omega, final_tip_error_m=tip, stop_check=sum((p["stop_check"] for p in parts), []),
                       wall_time_s=time.perf_counter() - t0, trajectories=kept, **out)
