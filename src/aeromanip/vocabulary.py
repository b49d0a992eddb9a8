"""The names the scenario, the Python API and the CLI accept, each defined once (no CasADi)."""

KINDS = ("euler", "geometric")  # the laws: Prop. 1 and Prop. 3
RETRACTIONS = ("exp", "cay", "rod2")  # the geometric law's retractions (§4.2); aeromanip.lie.RETRACTIONS has their maps
ESTIMATES = ("force", "torque")  # the disturbance observers (docs/ESTIMATION.md)
ENGINES = ("aeromanip", "mujoco")  # the plant engines
UNIT_TOL = 1e-3  # |norm - 1| accepted for a given unit vector (0.7071 is one); it is normalized
