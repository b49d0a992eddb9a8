"""A Monte-Carlo sweep over the plant (issue 11): masses and wind sampled per run, one compiled loop.

    .venv/bin/python benchmarks/plant_sweep.py [--runs 200] [--seed 0]

The scenario of benchmarks/robustness.py (the 5-joint Hextilt arm moves its CoM 0.4 m and every
joint within 2 s, then holds; 4 s at dt = 2 ms) with a [plant] table, so that the loop takes the
plant's parameters as inputs. Every run draws each link's mass scale from N(1, 0.1^2) (the
inertia scales with it) and a constant wind from N(0, 0.5^2) N per world axis; the same draws fly
with the nominal law and with the force and torque observers (ko = 20 /s, ki = 300 /s). Prints the
spread of the final errors of the tracked CoM (m) and of the worst joint (rad), and the wall time
(build, compile and runs).
"""

from __future__ import annotations

import argparse

import numpy as np
from robustness import scenario

from aeromanip.experiment import build
from aeromanip.sweep import sweep

MASS_SIGMA, WIND_SIGMA = 0.1, 0.5  # relative; N per axis


def spread(a: np.ndarray) -> str:
    """Median, 95th percentile and largest value."""
    return " / ".join(f"{v:.2e}" for v in np.percentile(a, [50, 95, 100]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    links = list(build(scenario("aeromanip", False, {}, None, 4.0)).plant_description.bodies)
    plant = {"mass_scale": 1 + MASS_SIGMA * rng.standard_normal((args.runs, len(links))),
             "wind": WIND_SIGMA * rng.standard_normal((args.runs, 3))}
    print(f"{args.runs} runs: each of {len(links)} links' mass x N(1, {MASS_SIGMA}^2), wind N(0, {WIND_SIGMA}^2) N per axis")
    print("law         final CoM error [m]: median / 95 % / max    final joint error [rad]: median / 95 % / max    wall [s]")
    for estimate in (False, True):
        res = sweep(scenario("aeromanip", estimate, {}, None, 4.0), plant=plant)
        ok = ~res.stopped
        com, joint = res.final_com_error_m[ok], res.final_joint_error_rad[ok]
        print(f"{'estimating' if estimate else 'nominal':10s}  {spread(com):38s}  {spread(joint):42s}  {res.wall_time_s:.1f}"
              + (f"  ({res.stopped.sum()} stopped)" if res.stopped.any() else ""))


if __name__ == "__main__":
    main()
