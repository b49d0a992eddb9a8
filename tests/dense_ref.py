"""Dense reference forms for the O(n) rewrites, and the zoo's models loaded once."""

import tomllib
from functools import cache
from pathlib import Path

import numpy as np

import aeromanip
from aeromanip.dynamics import com

ZOO = Path(__file__).parent / "data" / "zoo"
ZOO_ROBOTS = {r["file"]: r for r in tomllib.loads((ZOO / "zoo.toml").read_text())["robot"]}


@cache
def zoo_model(file: str):
    """The zoo's description ``file`` (tests/data/zoo), loaded with its manifest's base link."""
    spec = ZOO_ROBOTS[file]
    load = aeromanip.load_urdf if spec["format"] == "urdf" else aeromanip.load_mjcf
    return load(ZOO / file, base_link=spec.get("base_link"))


def dense_torque(model, r, xi, Z, u):
    """``M Z + dM/dt xi - [mu x omega; 1/2 xi^T dM xi] + S^T e3 u`` from the dense reduced forms (31), (32)."""
    M, Mdot = com.reduced_mass_matrix(model), com.mass_matrix_rate(model)
    free = com.momentum_rates(model)(r, xi, u, np.zeros(3 + model.n))
    return np.array(M(r) @ Z + Mdot(r, xi) - free).ravel()
