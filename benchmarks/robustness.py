"""Robustness of the laws to a plant that is not their model (issue 11), on both engines.

    .venv/bin/python benchmarks/robustness.py [--duration 4] [--markdown]

The 5-joint Hextilt aerial manipulator (example-robot-data) moves its CoM 0.4 m and every joint
within 2 s, then holds; the plant differs from the law's model by one thing per row: base mass
+-10 %, the base's CoM shifted 1 cm (x), 1 N of wind (x) with 0.5 m/s of Dryden-like turbulence,
a payload of 20 % of the arm's mass picked at the gripper at 2 s, or sensor noise (1 mm, 0.5 deg,
1 cm/s, 1 deg/s; joints 0.5 deg, 1 deg/s). Each runs with the nominal law and with the force and
torque observers (ko = 20 /s, ki = 300 /s, see tests/sim/test_plant_mismatch.py), on the compiled
aeromanip loop and on MuJoCo through the flight controller. Prints final and RMS errors of the
tracked CoM (m) and the worst joint (rad), and the wall time.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from aeromanip.errors import SimulationError
from aeromanip.experiment import (
    ControllerSpec, ModelSpec, PayloadSpec, PlantSpec, ReferenceSpec, Scenario, SensorSpec, WindSpec, Waypoints, build,
)

URDF = Path(__file__).parents[1] / "tests" / "data" / "zoo" / "example-robot-data" / "hextilt_flying_arm_5.urdf"
BASE, TIP = "hextilt__base_link", "flying_arm_5__gripper"
ARM_MASS = 1.686413 - 1.0194  # kg, everything but the hexarotor's own link
NOISE = SensorSpec(position=1e-3, attitude=np.deg2rad(0.5), velocity=0.01, angular_rate=np.deg2rad(1.0),
                   joints=np.deg2rad(0.5), joint_rates=np.deg2rad(1.0))
CASES = {
    "nominal": ({}, None),
    "base mass +10 %": ({"mass_scale": {BASE: 1.1}}, None),
    "base mass -10 %": ({"mass_scale": {BASE: 0.9}}, None),
    "base CoM shift 1 cm": ({"com_shift": {BASE: [0.01, 0.0, 0.0]}}, None),
    "wind 1 N + turbulence 0.5 m/s": ({"wind": WindSpec(force=(1.0, 0.0, 0.0), turbulence=0.5)}, None),
    "payload 20 % of the arm at 2 s": ({"payload": (PayloadSpec(TIP, 0.2 * ARM_MASS, 2.0),)}, None),
    "sensor noise": ({}, NOISE),
}


def scenario(engine: str, estimate: bool, plant: dict, sensors, duration: float) -> Scenario:
    ref = ReferenceSpec(com=Waypoints((0.0, 2.0), ((0, 0, 0), (0.3, 0.1, 0.2))),
                        joints=Waypoints((0.0, 2.0), ((0,) * 5, (0.3, -0.2, 0.2, 0.1, 0.3))))
    law = ControllerSpec(estimate=("force", "torque"), gains={"ko": 20.0, "ki": 300.0}) if estimate else ControllerSpec()
    return Scenario(duration=duration, dt=2e-3, model=ModelSpec(urdf=str(URDF), base_link=BASE), reference=ref,
                    controller=law, plant=PlantSpec(engine=engine, **plant), sensors=sensors)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=4.0)
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown (for the README)")
    args = ap.parse_args()
    head = ("case", "engine", "law", "final CoM [m]", "RMS CoM [m]", "final joint [rad]", "RMS joint [rad]", "wall [s]")
    rows, start = [], time.perf_counter()
    for case, (plant, sensors) in CASES.items():
        for engine in ("aeromanip", "mujoco"):
            for estimate in (False, True):
                t0 = time.perf_counter()
                try:
                    s = build(scenario(engine, estimate, plant, sensors, args.duration)).run().summary
                    cells = [f"{s[k]:.2e}" for k in ("final_com_error_m", "rms_com_error_m", "final_joint_error_rad",
                                                     "rms_joint_error_rad")]
                except SimulationError as e:  # a run-time check stopped it
                    cells = [f"stopped: {e.check} at {e.time:.2f} s"] + [""] * 3
                rows.append((case, engine, "estimating" if estimate else "nominal", *cells, f"{time.perf_counter() - t0:.1f}"))
                print("  ".join(rows[-1]), flush=True)
    total = time.perf_counter() - start
    if args.markdown:
        print("\n| " + " | ".join(head) + " |\n|" + "---|" * len(head))
        for r in rows:
            print("| " + " | ".join(r) + " |")
    print(f"\n{len(rows)} runs of {args.duration:g} s in {total:.0f} s")


if __name__ == "__main__":
    main()
