"""Gaussian draws of a sweep's runs: initial offsets and plant parameters around a scenario's own."""

from __future__ import annotations

import numpy as np

from aeromanip.errors import ArgumentError
from aeromanip.experiment.spec import PlantSpec
from aeromanip.model.variant import per_link


def gaussian_offsets(experiment, runs: int, com_sigma: float, rpy_sigma: float, joint_sigma: float,
                     rng: np.random.Generator, omega_sigma: float = 0.0) -> dict:
    """Initial offsets of ``runs`` runs drawn from ``rng``, Gaussian around the scenario's
    ``[initial]`` ones with standard deviations ``com_sigma`` (m), ``rpy_sigma`` and ``joint_sigma``
    (rad, or m for prismatic joints) per axis and joint, and with ``omega_sigma`` > 0 (rad/s) the
    base's angular velocity: the ``com_offsets``, ``rpy_offsets``, ``joint_offsets`` [and
    ``omega_offsets``] of :func:`aeromanip.sweep`, as ``aeromanip sweep`` draws them (``experiment``:
    the scenario's :class:`aeromanip.experiment.Experiment`; the spin is drawn last, so a seed gives
    the other offsets it gave without it)."""
    initial = experiment.scenario.initial
    com, rpy, joint = experiment.offsets(initial)
    out = {"com_offsets": com + com_sigma * rng.standard_normal((runs, 3)),
           "rpy_offsets": rpy + rpy_sigma * rng.standard_normal((runs, 3)),
           "joint_offsets": joint + joint_sigma * rng.standard_normal((runs, experiment.model.n))}
    if omega_sigma > 0:
        out["omega_offsets"] = np.asarray(initial.omega_offset) + omega_sigma * rng.standard_normal((runs, 3))
    return out


def gaussian_plant(experiment, runs: int, rng: np.random.Generator, mass_sigma: float = 0.0,
                   inertia_sigma: float = 0.0, com_shift_sigma: float = 0.0, wind_sigma: float = 0.0) -> dict:
    """Plant parameters of ``runs`` runs drawn from ``rng`` around the scenario's ``[plant]``
    values (those of an empty table if it has none): each link's mass and inertia scale times
    ``1 + sigma N(0, 1)`` (relative standard deviations ``mass_sigma``, ``inertia_sigma``), the
    base link's CoM shift plus ``com_shift_sigma`` (m) per axis, the wind force plus ``wind_sigma``
    (N, world frame) per axis; the ``plant`` of :func:`aeromanip.sweep`, as ``aeromanip sweep``
    draws it (only the parameters whose sigma is positive, drawn in that order). A draw of a
    non-positive scale is an :class:`ArgumentError` naming the sigma, the run and the link."""
    sc = experiment.scenario
    spec = sc.plant or PlantSpec()
    desc = experiment.model.description if sc.plant is None else experiment.plant_description
    links, plant = list(desc.bodies), {}
    for key, name, sigma in (("mass_scale", "mass_sigma", mass_sigma), ("inertia_scale", "inertia_sigma", inertia_sigma)):
        if sigma > 0:
            own = per_link(getattr(spec, key), links)
            plant[key] = np.array([own[k] for k in links]) * (1 + sigma * rng.standard_normal((runs, len(links))))
            if np.any(plant[key] <= 0):
                i, j = np.argwhere(plant[key] <= 0)[0]
                raise ArgumentError(f"{name}: {sigma:g} draws a non-positive factor (run {i}, link {links[j]!r}); it is "
                                    "a relative standard deviation: use a smaller one (e.g. 0.1)")
    if com_shift_sigma > 0:
        own = dict(spec.com_shift)
        plant["com_shift"] = own | {desc.base: np.asarray(own.get(desc.base, np.zeros(3)))
                                    + com_shift_sigma * rng.standard_normal((runs, 3))}
    if wind_sigma > 0:
        plant["wind"] = np.asarray(spec.wind.force) + wind_sigma * rng.standard_normal((runs, 3))
    return plant
