"""Sweep throughput, runs/s: in this process (CasADi's threads on all cores) and on a Dask
LocalCluster of two worker processes (one thread each) on the loopback address, with the check
that both give the same SweepResult bit for bit.

    .venv/bin/pip install -e '.[dask]' && .venv/bin/python benchmarks/sweeps.py [--runs 10000] [--duration 1.0]

The scenario is the reach manoeuvre (hexrotor preset, tip IK, dt = 1 ms) cut to ``--duration``
seconds, from Gaussian offsets as `aeromanip sweep` draws them (seed 0). The local sweep runs
first and fills the compile cache, from which the workers load the loop. Cluster start-up is
not timed; each worker's one build of the loop is. Not part of the test suite.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
from distributed import Client, LocalCluster

from aeromanip.experiment import build, load_scenario, shipped_scenario
from aeromanip.experiment.sampling import gaussian_offsets
from aeromanip.sweep import sweep


def same(a, b) -> bool:
    """Whether two SweepResults agree exactly in every field but the wall time (NaN equal to NaN)."""
    def equal(x, y):
        return x == y if isinstance(x, (list, dict)) or x is None else np.array_equal(x, y, equal_nan=True)

    return all(equal(getattr(a, f.name), getattr(b, f.name)) for f in fields(a) if f.name != "wall_time_s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--duration", type=float, default=1.0, help="s of the reach manoeuvre per run")
    ap.add_argument("--chunk", type=int, default=64, help="runs per batch (one compiled map call)")
    args = ap.parse_args()

    sc = replace(load_scenario(shipped_scenario("reach")), duration=args.duration)
    kw = {**gaussian_offsets(build(sc), args.runs, 0.05, 0.1, 0.05, np.random.default_rng(0)), "chunk": args.chunk}
    cpu = next((ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                if "model name" in ln), platform.processor()) if Path("/proc/cpuinfo").exists() else platform.processor()
    print(f"machine: {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python {platform.python_version()}")
    print(f"{args.runs} runs of the reach manoeuvre, {args.duration:g} s at dt = {sc.dt:g} s, batches of {args.chunk}")

    local = sweep(sc, **kw)
    print(f"  local (threads)              {local.wall_time_s:8.1f} s   {args.runs / local.wall_time_s:8.1f} runs/s")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None) as cluster, \
            Client(cluster) as client:
        t0 = time.perf_counter()
        remote = sweep(sc, scheduler=client, **kw)
        wall = time.perf_counter() - t0
    print(f"  Dask LocalCluster, 2 workers {wall:8.1f} s   {args.runs / wall:8.1f} runs/s")
    print(f"  same results bit for bit: {same(local, remote)}; {int(local.stopped.sum())} runs stopped by a check")


if __name__ == "__main__":
    main()
