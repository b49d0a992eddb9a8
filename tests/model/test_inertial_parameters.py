"""The bodies' inertial parameters as inputs (the parametric plant): the rigid-body functions of
the parameters reproduce the numeric ones, are linear in them where the dynamics are, and follow
a variant of the description."""

import casadi as ca
import numpy as np
import pytest

from aeromanip.model import Model
from aeromanip.model.rbd import INERTIAL_PARAMETERS, parametric_inertia, spatial_inertia
from aeromanip.model.variant import vary


def random_state(model, rng):
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    R *= np.sign(np.linalg.det(R))
    return R, rng.uniform(-1, 1, model.n), rng.normal(size=model.nv), rng.normal(size=6), rng.normal(size=model.n)


def test_parameters_give_each_body_its_spatial_inertia(any_model):
    params = any_model.inertial_parameters
    bodies = any_model.description.tree.bodies
    assert params.size == len(INERTIAL_PARAMETERS) * len(bodies)
    for k, b in enumerate(bodies):
        np.testing.assert_allclose(np.array(parametric_inertia(ca.DM(params[10 * k : 10 * k + 10]))),
                                   spatial_inertia(b.mass, b.com, b.inertia), rtol=0, atol=1e-15 * max(1.0, b.mass))


def assert_parametric_functions_are(model, p, expected, rng, mass_atol=1e-14):
    """``model``'s functions of the inertial parameters at ``p`` equal ``expected``'s own at random states."""
    for _ in range(3):
        R, r, xi, wrench, tau_r = random_state(model, rng)
        a = np.array(expected.f_forward_dynamics_wrench(R, r, xi, wrench, tau_r))
        np.testing.assert_allclose(np.array(model.f_forward_dynamics_params(R, r, xi, wrench, tau_r, p)), a,
                                   rtol=1e-10, atol=1e-10 * np.abs(a).max())
        np.testing.assert_allclose(np.array(model.f_mass_matrix_params(r, p)), expected.mass_matrix(r), rtol=0, atol=mass_atol)
        np.testing.assert_allclose(np.array(model.f_com_params(r, p)).ravel(), expected.com(r), rtol=0, atol=1e-14)


def test_functions_of_the_parameters_equal_the_models_own(every_model):
    assert_parametric_functions_are(every_model, every_model.inertial_parameters, every_model, np.random.default_rng(4))


@pytest.fixture(scope="module")
def varied(hexrotor):
    """A variant of the hexrotor with every kind of change on several links."""
    links = list(hexrotor.description.bodies)
    desc = vary(hexrotor.description, {links[0]: 1.1, links[-1]: 0.8}, {links[1]: 1.3},
                {links[0]: [0.01, -0.02, 0.005], links[-1]: [0.0, 0.03, 0.0]}, [(links[-1], 0.05)])
    return Model(desc, gravity=hexrotor.gravity)


def test_the_models_tree_with_a_variants_parameters_is_the_variant(hexrotor, varied):
    """A variant changes the bodies only: the nominal tree driven by the variant's parameters is
    the variant's own model."""
    p = varied.inertial_parameters
    assert not np.allclose(p, hexrotor.inertial_parameters)
    assert_parametric_functions_are(hexrotor, p, varied, np.random.default_rng(5), mass_atol=1e-13)


def test_the_mass_matrix_is_linear_in_the_parameters(hexrotor, varied):
    r = np.random.default_rng(6).uniform(-1, 1, hexrotor.n)
    p1, p2 = hexrotor.inertial_parameters, varied.inertial_parameters
    M1, M2, M = (np.array(hexrotor.f_mass_matrix_params(r, p)) for p in (p1, p2, 0.3 * p1 + 1.7 * p2))
    np.testing.assert_allclose(M, 0.3 * M1 + 1.7 * M2, rtol=0, atol=1e-13)
