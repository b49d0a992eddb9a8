"""The test scenario of the real-conditions tests (issue 11): the published 5-joint Hextilt arm,
shared by tests/sim/test_plant_mismatch.py, test_parametric_plant.py and tests/test_sweep_plant.py."""

from pathlib import Path

from aeromanip.experiment import ControllerSpec, ModelSpec, PlantSpec, ReferenceSpec, Scenario, WindSpec, Waypoints

URDF = Path(__file__).parent / "data" / "zoo" / "example-robot-data" / "hextilt_flying_arm_5.urdf"
BASE, TIP = "hextilt__base_link", "flying_arm_5__gripper"
BOTH = ("force", "torque")
GAINS = {"ko": 20.0, "ki": 300.0}
MISMATCH = dict(mass_scale={BASE: 1.1}, com_shift={BASE: [0.01, 0.0, 0.0]}, wind=WindSpec(force=(1.0, 0.0, 0.0)))
ENGINES = ["aeromanip", "mujoco"]


def scenario(engine="aeromanip", estimate=BOTH, duration=4.0, sensors=None, gains=GAINS, **plant):
    """A 2 s move of the CoM (0.4 m) and of every joint, then a hold, at dt = 2 ms."""
    ref = ReferenceSpec(com=Waypoints((0.0, 2.0), ((0, 0, 0), (0.3, 0.1, 0.2))),
                        joints=Waypoints((0.0, 2.0), ((0,) * 5, (0.3, -0.2, 0.2, 0.1, 0.3))))
    return Scenario(duration=duration, dt=2e-3, model=ModelSpec(urdf=str(URDF), base_link=BASE), reference=ref,
                    controller=ControllerSpec(estimate=estimate, gains=gains if estimate else {}),
                    plant=PlantSpec(engine=engine, **plant), sensors=sensors)
