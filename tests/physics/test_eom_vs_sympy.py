"""The recursive Newton-Euler mass matrix and bias forces against an independent
Lagrange derivation (SymPy, tests/physics/sympy_oracle.py) at random states."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from heelstrike.core import dynamics as D
from heelstrike.core import layout as L
from heelstrike.model import pack_parameters
from helpers import build
from sympy_oracle import make_oracle

TOL = 1e-9


def oracle_params(body):
    p = {"gravity": body.gravity, "foot_mass": body.foot.mass,
         "foot_inertia": body.foot.inertia}
    for point in ("heel", "toe", "ankle"):
        p[f"{point}_u"], p[f"{point}_v"] = getattr(body.foot, point)
    for name in ("shank", "thigh", "trunk"):
        seg = getattr(body, name)
        p[f"{name}_mass"] = seg.mass
        p[f"{name}_length"] = seg.length
        p[f"{name}_inertia"] = seg.inertia
        p[f"{name}_com_fraction"] = seg.com_fraction
    return p


def random_body(rng):
    """bretz2000 with every parameter perturbed, off-centre COMs, offset foot points."""
    seg = lambda: {"mass": rng.uniform(1, 60), "length": rng.uniform(0.2, 0.8),
                   "inertia": rng.uniform(0.01, 2), "com_fraction": rng.uniform(0.2, 0.8)}
    return build(body={"gravity": rng.uniform(1, 20),
                       "foot": {"mass": rng.uniform(0.5, 2), "inertia": rng.uniform(0.01, 0.1),
                                "heel": list(rng.uniform(-0.1, 0.0, 2)),
                                "toe": [rng.uniform(0.1, 0.2), rng.uniform(-0.05, 0.0)],
                                "ankle": list(rng.uniform(-0.08, 0.08, 2))},
                       "shank": seg(), "thigh": seg(), "trunk": seg()})


@pytest.fixture(scope="module", params=[0, 1, 2])
def case(request):
    rng = np.random.default_rng(request.param)
    sc = build() if request.param == 0 else random_body(rng)
    return sc, pack_parameters(sc), make_oracle(oracle_params(sc.body)), rng


def random_state(rng):
    q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(-np.pi, np.pi, 4)])
    qd = rng.uniform(-5, 5, 6)
    return q, qd


def test_mass_matrix_matches_lagrange(case):
    _, P, oracle, rng = case
    for _ in range(20):
        q, _ = random_state(rng)
        M = D.mass_matrix(P, q)
        want = oracle.mass_matrix(q)
        assert_allclose(M, want, rtol=0, atol=TOL * np.abs(want).max())
        assert_allclose(M, M.T, rtol=0, atol=1e-12 * np.abs(want).max())


def test_bias_forces_match_lagrange(case):
    _, P, oracle, rng = case
    for _ in range(20):
        q, qd = random_state(rng)
        h = D.bias_forces(P, q, qd)
        want = oracle.bias(q, qd)
        assert_allclose(h, want, rtol=0, atol=TOL * np.abs(want).max())


def test_contact_generalized_forces_are_jacobian_transpose(case):
    """Q_contact = J_p^T F_p, with J_p from the oracle's point kinematics."""
    sc, P, oracle, rng = case
    for _ in range(10):
        q, qd = random_state(rng)
        forces = np.empty((L.N_POINTS, 2))
        energy = np.empty(2)
        zdot = np.empty(2 * L.MAX_LAYERS)
        active = np.ones(L.N_POINTS, dtype=np.bool_)
        # put both points inside the surface so the law pushes
        q[1] = 0.0
        x = np.zeros(L.N_STATE)
        x[:6], x[6:12] = q, qd
        Q = D.contact_forces(P, x, active, forces, energy, zdot)
        want = sum(oracle.point_jacobian(name, q).T @ forces[p, [0, 1]]
                   for p, name in enumerate(("heel", "toe")))
        assert_allclose(Q, want, rtol=0, atol=1e-10 * np.abs(forces).max())
        for p, name in enumerate(("heel", "toe")):
            x, y, vx, vy, _, _ = D.point_kinematics(P, q, qd, p)
            assert_allclose([x, y], oracle.point_position(name, q), atol=1e-14)
            assert_allclose([vx, vy], oracle.point_jacobian(name, q) @ qd, atol=1e-12)


def test_torque_mapping_matches_virtual_work(case):
    _, _, oracle, rng = case
    tau = rng.normal(size=3)
    assert_allclose(D.torque_generalized(tau), oracle.generalized_torque(tau), atol=1e-14)


def test_accelerations_with_torques_and_contact(case):
    sc, P, oracle, rng = case
    q, qd = random_state(rng)
    tau = rng.normal(scale=50, size=3)
    Fh, Ft = rng.normal(scale=300, size=2), rng.normal(scale=300, size=2)
    Qc = oracle.point_jacobian("heel", q).T @ Fh + oracle.point_jacobian("toe", q).T @ Ft
    qdd = D.accelerations(P, q, qd, tau, Qc)
    want = oracle.accelerations(q, qd, tau, {"heel": Fh, "toe": Ft})
    assert_allclose(qdd, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def test_kinetic_and_potential_energy_match(case):
    sc, P, oracle, rng = case
    q, qd = random_state(rng)
    x = np.zeros(L.N_STATE)
    x[:6], x[6:12] = q, qd
    q[1] = 5.0   # no contact
    x[1] = 5.0
    out = np.empty(L.N_OBS)
    D.observe(P, x, out)
    kinetic, potential = oracle.energy(q, qd)
    names = L.OBS_NAMES
    assert out[names.index("energy_kinetic_J")] == pytest.approx(kinetic, rel=1e-10)
    assert out[names.index("energy_potential_J")] == pytest.approx(potential, rel=1e-10)


def mass_matrix_by_unit_accelerations(P, q):
    """The thesis's method (Eqs. 4.10-4.13): column j of M is the generalized force of
    rnea with zero rates, no gravity and a unit acceleration of coordinate j."""
    M = np.empty((6, 6))
    jf, jt = np.empty((3, 2)), np.empty(3)
    for j in range(6):
        unit = np.zeros(6)
        unit[j] = 1.0
        M[:, j] = D.rnea(P, q, np.zeros(6), unit, 0.0, jf, jt)
    return M


def test_mass_matrix_equals_the_unit_acceleration_method(case):
    """The Jacobian-form M the solver uses against six passes of the inverse dynamics."""
    _, P, _, rng = case
    for _ in range(20):
        q, _ = random_state(rng)
        want = mass_matrix_by_unit_accelerations(P, q)
        assert_allclose(D.mass_matrix(P, q), want, rtol=0, atol=1e-12 * np.abs(want).max())


def test_bias_forces_equal_the_inverse_dynamics_at_zero_acceleration(case):
    """Kane's-form h the solver uses against rnea with zero accelerations and gravity."""
    _, P, _, rng = case
    jf, jt = np.empty((3, 2)), np.empty(3)
    for _ in range(20):
        q, qd = random_state(rng)
        want = D.rnea(P, q, qd, np.zeros(6), P[L.GRAVITY], jf, jt)
        assert_allclose(D.bias_forces(P, q, qd), want, rtol=0, atol=1e-12 * np.abs(want).max())


def test_cholesky_solve_matches_numpy():
    rng = np.random.default_rng(5)
    for n in range(1, 7):
        A = rng.normal(size=(n, n))
        A = A @ A.T + n * np.eye(n)
        b = rng.normal(size=n)
        assert_allclose(D.solve_spd(A.copy(), b.copy()), np.linalg.solve(A, b), rtol=1e-12)
