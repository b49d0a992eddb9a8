"""Cost of a long flight: build + compile time and peak memory of a 10 s and a 1 h flight at 1 ms.

    .venv/bin/python benchmarks/long_flight.py

Each case runs in a fresh process with an empty compile cache: the hexrotor preset flies
examples/track.toml's manoeuvre stretched to the duration (waypoint times scaled alike), at
dt = 1 ms, recorded every ``record_dt``; a last case holds the law over control_dt = 0.1 s (its
build is what is measured: the hold is too long for the default gains, and the run stops).
Prints build + compile time (s), run time (s), recorded samples and the process's peak resident
memory (GB), the median build + compile time of REPEATS fresh builds of each duration, then the memory the 1 h flight would need recorded at every step, which the loop
refuses up front when it exceeds the memory available. Not part of the test suite.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

EXAMPLE = Path(__file__).parents[1] / "examples" / "track.toml"
REPEATS = 5  # builds per duration for the medians: single timings move by a factor 2 on a shared machine

CASE = r"""
import json, resource, sys, time
from pathlib import Path
import aeromanip
from aeromanip.experiment import build, scenario_from_toml
import tomllib

duration, record_dt, control_dt, run = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3], sys.argv[5] == "run"
data = tomllib.loads(Path(sys.argv[4]).read_text())
scale = duration / data["duration"]
data["duration"], data["record_dt"] = duration, record_dt
if control_dt != "none":
    data["control_dt"] = float(control_dt)
for k in ("com_times", "yaw_times", "joint_times"):
    data["reference"][k] = [t * scale for t in data["reference"][k]]
sc = scenario_from_toml(data, "long")
t0 = time.perf_counter()
exp = build(sc)
exp.loop._chunk()  # generate, compile and load the C of the loop
t1 = time.perf_counter()
try:
    samples, stopped = len(exp.run().data["t"]) if run else 0, ""
except aeromanip.SimulationError as e:  # a hold too long for the gains: the build is what is measured
    samples, stopped = 0, str(e)
t2 = time.perf_counter()
print(json.dumps({"build_s": t1 - t0, "run_s": t2 - t1, "samples": samples, "stopped": stopped,
                  "channels": len(exp.loop.names),
                  "every_step_GB": exp.loop.record_bytes(duration) * round(record_dt / sc.period) / 1e9,
                  "peak_GB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e9}))
"""


def case(duration: float, record_dt: float, control_dt: float | None = None, run: bool = True) -> dict:
    """One flight (or only its build, without ``run``) in a fresh process with an empty compile
    cache; its measurements."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "AEROMANIP_CACHE_DIR": cache}
        out = subprocess.run([sys.executable, "-c", CASE, str(duration), str(record_dt), str(control_dt).lower(),
                              str(EXAMPLE), "run" if run else "build"], env=env, capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"case {duration} s failed:\n{out.stderr}")
    return json.loads(out.stdout.splitlines()[-1])


def main() -> None:
    cases = [("10 s, record_dt = 1 ms", (10.0, 0.001)), ("10 s, record_dt = 10 ms", (10.0, 0.01)),
             ("1 h, record_dt = 10 ms", (3600.0, 0.01)), ("1 h, record_dt = 1 ms", (3600.0, 0.001)),
             ("10 s, control_dt = 0.1 s", (10.0, 0.1, 0.1))]
    print(f"{'flight at dt = 1 ms':28s} {'build+compile':>14s} {'run':>9s} {'samples':>9s} {'peak memory':>12s}")
    rows = []
    for name, args in cases:
        rows.append((name, r := case(*args)))
        print(f"{name:28s} {r['build_s']:12.2f} s {r['run_s']:7.1f} s {r['samples']:9d} {r['peak_GB']:9.2f} GB"
              + (f"  (stopped: {r['stopped'][:60]}...)" if r["stopped"] else ""), flush=True)
    builds = {d: np.median([case(d, 0.01, run=False)["build_s"] for _ in range(REPEATS)]) for d in (10.0, 3600.0)}
    print(f"build + compile, median of {REPEATS} fresh processes: 10 s {builds[10.0]:.2f} s, 1 h {builds[3600.0]:.2f} s, "
          f"ratio {builds[3600.0] / builds[10.0]:.2f}")
    print(f"1 h recorded at every step: {rows[2][1]['every_step_GB']:.2f} GB of records "
          f"({rows[2][1]['channels']} channels)")


if __name__ == "__main__":
    main()
