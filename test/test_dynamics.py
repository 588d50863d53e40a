"""Vehicle models and integration: analytic steady states, energy, skew symmetry, RK4 vs scipy."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from auv_fsmc.core.disturbances import SinusoidDisturbance
from auv_fsmc.core.integrators import rk4_step
from auv_fsmc.core.models import PaperModel, make_model
from auv_fsmc.core.models.fossen6dof import Fossen6DOFModel, m2c
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.plant import Plant
from auv_fsmc.core.vehicle import load_vehicle, parse_vehicle

PAPER = load_vehicle(config_dir() / "vehicles/paper.yaml")
REMUS = load_vehicle(config_dir() / "vehicles/remus100.yaml")


def run_constant(model, tau, T=120.0, dt=0.1):
    plant = Plant(model, dt)
    while plant.t < T - 1e-9:
        plant.step(tau)
    return plant.true_nav()


@pytest.mark.parametrize("model_name", ["paper", "fossen6dof"])
def test_steady_surge_speed_is_sqrt_tau_over_drag(model_name):
    nav = run_constant(make_model(model_name, PAPER), (100.0, 0, 0, 0, 0, 0))
    assert nav.u == pytest.approx(math.sqrt(100.0 / 100.0), rel=1e-6)  # 100 N -> 1 m/s


def test_steady_heave_and_yaw_rates_paper_model():
    nav = run_constant(PaperModel(PAPER), (0, 0, 50.0, 0, 0, 0))
    assert nav.w == pytest.approx(math.sqrt(50.0 / 215.25), rel=1e-6)
    nav = run_constant(PaperModel(PAPER), (0, 0, 0, 0, 0, 4.0))
    assert nav.r == pytest.approx(math.sqrt(4.0 / 9.0), rel=1e-6)


def test_remus_nominal_thrust_gives_nominal_speed():
    """Prestero's nominal propeller thrust 3.86 N against X_uu = -1.62 kg/m: 1.54 m/s.
    The finless REMUS hull is pitch-unstable at that speed (Munk moment 34.6 u w against
    z_g W = 5.9 N m/rad; the fins are not modelled), so this check puts the CG on the CB,
    where surge thrust excites no pitch at all."""
    import yaml
    doc = yaml.safe_load((config_dir() / "vehicles/remus100.yaml").read_text())
    doc["rigid_body"]["r_g"] = [0.0, 0.0, 0.0]
    nav = run_constant(make_model("fossen6dof", parse_vehicle(doc)), (3.86, 0, 0, 0, 0, 0), T=300.0)
    assert nav.u == pytest.approx(math.sqrt(3.86 / 1.62), rel=1e-5)


def test_table1_coefficients_are_read_verbatim():
    s = PAPER.semi
    assert (s.m_u, s.m_w, s.m_r, s.c_u, s.c_r, s.d_u, s.d_w, s.d_r) == (82.5, 226.0, 10.84, 226.0, 133.5, 100.0,
                                                                      215.25, 9.0)
    # the 6-DOF section reproduces Table 1's sums, and gives m_v - m_u = 143.5 for the Munk moment
    six = make_model("fossen6dof", PAPER)
    assert (six.M[0, 0], six.M[2, 2], six.M[5, 5]) == (82.5, 226.0, 10.84)


vel = st.floats(-3.0, 3.0)


@given(vel, vel, vel, vel)
@settings(max_examples=400)
def test_paper_model_power_is_never_positive_without_input(u, v, w, r):
    """dE/dt = nu . M nu' <= 0 with tau = d = 0, even with Table 1's 133.5 (the Coriolis terms then
    inject 10 u v r, which the quadratic damping always dominates)."""
    m = PaperModel(PAPER)
    x = (0.0, 0.0, 0.0, 0.3, u, v, w, r)
    dx = m.deriv(0.0, x, (0.0,) * 6, (0.0,) * 6)
    p = m.p
    power = p.m_u * u * dx[4] + p.m_v * v * dx[5] + p.m_w * w * dx[6] + p.m_r * r * dx[7]
    assert power <= 1e-12


def test_paper_model_coriolis_conserves_energy_when_consistent():
    """With c_r = m_v - m_u (143.5) and no damping the Coriolis terms do no work."""
    doc = {"semi_decoupled": dict(m_u=82.5, m_v=226.0, m_w=226.0, m_r=10.84, c_u=226.0, c_v=82.5, c_r=143.5,
                                  d_u=0.0, d_v=0.0, d_w=0.0, d_r=0.0)}
    m = PaperModel(parse_vehicle(doc))
    plant = Plant(m, 0.01, (0, 0, 0, 0, 1.0, 0.3, 0.2, 0.4))
    E0 = m.kinetic_energy(plant.x)
    for _ in range(2000):
        plant.step((0.0,) * 6)
    assert m.kinetic_energy(plant.x) == pytest.approx(E0, rel=1e-6)


@pytest.mark.parametrize("vehicle", [PAPER, REMUS], ids=["paper", "remus100"])
def test_6dof_structure(vehicle):
    m = Fossen6DOFModel(vehicle)
    assert np.allclose(m.M, m.M.T)
    assert np.all(np.linalg.eigvalsh(m.M) > 0)
    rng = np.random.default_rng(1)
    for _ in range(50):
        nu = rng.normal(size=6)
        for C in (m2c(m.M_RB, nu), m2c(m.M_A, nu)):
            np.testing.assert_allclose(C, -C.T, atol=1e-12)


def test_m2c_equals_fossen_added_mass_matrix():
    """For a diagonal M_A, m2c gives Fossen's C_A (2011, eq. 6.52)."""
    Xu, Yv, Zw, Kp, Mq, Nr = -1.0, -2.0, -3.0, -0.4, -0.5, -0.6
    u, v, w, p, q, r = 0.7, -0.2, 0.3, 0.1, -0.4, 0.25
    C = m2c(-np.diag([Xu, Yv, Zw, Kp, Mq, Nr]), np.array([u, v, w, p, q, r]))
    C_fossen = np.array([
        [0, 0, 0, 0, -Zw * w, Yv * v],
        [0, 0, 0, Zw * w, 0, -Xu * u],
        [0, 0, 0, -Yv * v, Xu * u, 0],
        [0, -Zw * w, Yv * v, 0, -Nr * r, Mq * q],
        [Zw * w, 0, -Xu * u, Nr * r, 0, -Kp * p],
        [-Yv * v, Xu * u, 0, -Mq * q, Kp * p, 0],
    ])
    np.testing.assert_allclose(C, C_fossen, atol=1e-15)


@pytest.mark.parametrize("vehicle", [PAPER, REMUS], ids=["paper", "remus100"])
def test_6dof_mechanical_energy_never_grows_without_input(vehicle):
    """Kinetic + potential energy of weight and buoyancy is non-increasing with tau = d = 0."""
    m = Fossen6DOFModel(vehicle)
    rng = np.random.default_rng(7)
    for _ in range(5):
        eta = np.concatenate([rng.normal(size=3), rng.uniform(-0.6, 0.6, 3)])
        nu = rng.normal(scale=0.8, size=6)
        plant = Plant(m, 0.01, np.concatenate([eta, nu]))
        E = [m.kinetic_energy(plant.x) + m.potential_energy(plant.x[:6])]
        for _ in range(1500):
            plant.step((0.0,) * 6)
            E.append(m.kinetic_energy(plant.x) + m.potential_energy(plant.x[:6]))
        assert np.all(np.diff(E) <= 1e-9 * max(1.0, E[0]))
        assert E[-1] < E[0]


def test_6dof_kinetic_energy_never_grows_without_restoring():
    doc = {"rigid_body": {"mass": 30.0, "inertia": {"Ixx": 0.2, "Iyy": 3.0, "Izz": 3.0}, "r_g": [0.0, 0.0, 0.0]},
           "hydrostatics": {"W": 294.0, "B": 294.0},
           "added_mass": {"X_udot": -1.0, "Y_vdot": -30.0, "Z_wdot": -30.0, "K_pdot": -0.05, "M_qdot": -4.0,
                          "N_rdot": -4.0},
           "damping_quadratic": {"X_uu": -2.0, "Y_vv": -100.0, "Z_ww": -100.0, "K_pp": -0.1, "M_qq": -9.0,
                                 "N_rr": -9.0}}
    m = Fossen6DOFModel(parse_vehicle(doc))
    plant = Plant(m, 0.01, np.array([0, 0, 0, 0.2, -0.1, 0.5, 1.0, 0.5, -0.3, 0.8, 0.4, -0.6]))
    E = [m.kinetic_energy(plant.x)]
    for _ in range(1000):
        plant.step((0.0,) * 6)
        E.append(m.kinetic_energy(plant.x))
    assert np.all(np.diff(E) <= 1e-12)


def _reference(model, x0, tau, dist, T):
    f = lambda t, x: np.asarray(model.deriv(t, tuple(x) if isinstance(model, PaperModel) else x, tau, dist(t)))
    return solve_ivp(f, (0.0, T), np.asarray(x0, dtype=float), method="DOP853", rtol=1e-12, atol=1e-12).y[:, -1]


def _rk4(model, x0, tau, dist, T, dt):
    x = x0 if isinstance(model, PaperModel) else np.asarray(x0, dtype=float)
    f = lambda t, x: model.deriv(t, x, tau, dist(t))
    for k in range(int(round(T / dt))):
        x = rk4_step(f, k * dt, x, dt)
    return np.asarray(x)


@pytest.mark.parametrize("model_name,vehicle", [("paper", PAPER), ("fossen6dof", REMUS)])
def test_rk4_agrees_with_solve_ivp_at_fourth_order(model_name, vehicle):
    """A turning, diving manoeuvre under the paper's time-varying disturbance."""
    model = make_model(model_name, vehicle)
    x0 = model.initial_state((0, 0, 1.0, 0.0, 0.05, 0.3), (0.8, 0.0, 0.05, 0, 0, 0.1))
    tau = (60.0, 0.0, 20.0, 0.0, 0.0, 1.5) if model_name == "paper" else (3.0, 0.0, 1.0, 0.0, 0.0, 0.3)
    dist = SinusoidDisturbance()
    T = 30.0
    ref = _reference(model, x0, tau, dist, T)
    dts = (0.1, 0.05, 0.025, 0.0125)
    err = [np.max(np.abs(_rk4(model, x0, tau, dist, T, dt) - ref)) for dt in dts]
    assert err[0] < 1e-3 and err[2] < 1e-6
    # Convergence order: 4 for smooth dynamics (ratio 16 per halving); the damping |nu|nu is only
    # C^1 where a velocity crosses zero, which costs an order locally, so the bound is 3 (a ratio of
    # 2^3 per halving). Fitted over four halvings, since single ratios of errors near 1e-8 swing with
    # the sign changes of the error (REMUS, its roll damped by the fin pairs: 41, 3.8, 15; fitted 3.5),
    # and the error falls at every halving.
    order = np.polyfit(np.log(dts), np.log(err), 1)[0]
    assert order > 3.0 and all(a > 2.0 * b for a, b in zip(err, err[1:])), (order, err)


@pytest.mark.parametrize("vehicle", [PAPER, REMUS], ids=["paper", "remus100"])
def test_6dof_fast_path_equals_the_matrix_form(vehicle):
    """The float fast path of eq. 2 and its matrix form agree for random states, wrenches and currents."""
    m = Fossen6DOFModel(vehicle)
    rng = np.random.default_rng(3)
    for _ in range(200):
        x = np.concatenate([rng.normal(size=3), rng.uniform(-1.2, 1.2, 3), rng.normal(size=6)])
        tau, d, vc = rng.normal(size=6) * 20, rng.normal(size=6), rng.normal(size=3) * 0.5
        np.testing.assert_allclose(m.deriv(0.0, tuple(x), tuple(tau), tuple(d), tuple(vc)),
                                   m.deriv_matrix(0.0, x, tau, d, vc), rtol=1e-10, atol=1e-10)


def test_6dof_kinematics_are_eq_1():
    """The position/attitude rates of the 6-DOF model are J(eta) nu (eq. 1)."""
    from auv_fsmc.core.kinematics import jacobian
    m = Fossen6DOFModel(REMUS)
    rng = np.random.default_rng(11)
    for _ in range(50):
        x = np.concatenate([rng.normal(size=3), rng.uniform(-1.2, 1.2, 3), rng.normal(size=6)])
        eta_dot = np.asarray(m.deriv(0.0, tuple(x), (0.0,) * 6, (0.0,) * 6))[:6]
        np.testing.assert_allclose(eta_dot, jacobian(x[:6]) @ x[6:], atol=1e-12)


# -- currents: added mass and damping on the velocity relative to the water ------------------

def _drift(model_name, vc, psi, steps=1000):
    from auv_fsmc.core.disturbances import Current
    m = make_model(model_name, PAPER)
    c, s = math.cos(psi), math.sin(psi)
    nu_c = (vc[0] * c + vc[1] * s, -vc[0] * s + vc[1] * c, 0.0)      # the current in body axes
    x0 = m.initial_state((0.0, 0.0, 1.0, 0.0, 0.0, psi), (*nu_c, 0.0, 0.0, 0.0))
    plant = Plant(m, 0.1, x0, current=Current(vc))
    for _ in range(steps):
        plant.step((0.0,) * 6)
    return plant.true_nav()


@pytest.mark.parametrize("model_name", ["paper", "fossen6dof"])
def test_a_vehicle_drifting_with_the_current_feels_no_force(model_name):
    """At rest in the water (nu_r = 0), 30 degrees to a 0.3 m/s current: no damping, no added-mass
    Coriolis; the rigid-body terms are zero with no rotation. It drifts with the current, its
    heading and yaw rate unchanged (with the Coriolis terms on nu, the paper model turned it)."""
    vc, psi = (0.3 * math.cos(0.5), 0.3 * math.sin(0.5), 0.0), 0.5 - math.radians(30)
    n = _drift(model_name, vc, psi)
    assert abs(n.r) < 1e-12 and n.psi == pytest.approx(psi, abs=1e-12)
    assert (n.x, n.y) == (pytest.approx(100.0 * vc[0], abs=1e-9), pytest.approx(100.0 * vc[1], abs=1e-9))


def test_thrust_in_a_head_current_settles_at_the_analytic_relative_speed():
    """tau_X = 50 N into a 0.3 m/s head current: d_u u_r |u_r| = tau_X, so u_r = sqrt(50 / 100)
    and the speed over ground is u_r - 0.3."""
    from auv_fsmc.core.disturbances import Current
    m = PaperModel(PAPER)
    plant = Plant(m, 0.1, m.initial_state((0.0,) * 6, (0.0,) * 6), current=Current((-0.3, 0.0, 0.0)))
    for _ in range(3000):
        plant.step((50.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    n = plant.true_nav()
    assert n.u == pytest.approx(math.sqrt(0.5) - 0.3, abs=1e-9) and abs(n.v) < 1e-12 and abs(n.r) < 1e-12


@settings(max_examples=60, deadline=None)
@given(st.tuples(st.floats(-1.5, 1.5), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)),
       st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)), st.floats(-3.1, 3.1))
def test_kinetic_energy_relative_to_the_water_never_grows_unforced(nu, vc, psi):
    """In a constant current the paper model's kinetic energy relative to the water is
    non-increasing without input (Table 1's c_u - c_v - c_r = 10 injects 10 u_r v_r r, which the
    quadratic damping always dominates: AM-GM)."""
    from auv_fsmc.core.disturbances import Current
    m = PaperModel(PAPER)
    cur = (vc[0], vc[1], 0.0)
    plant = Plant(m, 0.05, m.initial_state((0.0, 0.0, 0.0, 0.0, 0.0, psi), (nu[0], nu[1], nu[2], 0.0, 0.0, nu[3])),
                  current=Current(cur))
    E = [m.kinetic_energy(plant.x, cur)]
    for _ in range(400):
        plant.step((0.0,) * 6)
        E.append(m.kinetic_energy(plant.x, cur))
    assert np.all(np.diff(E) <= 1e-9 * max(1.0, E[0]))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), vehicle=st.sampled_from(["paper", "remus100"]), sinusoid=st.booleans(),
       fast=st.booleans())
def test_the_plants_one_call_step_is_the_objects_rk4_bit_for_bit(seed, vehicle, sinusoid, fast):
    """Plant.step on the 6-DOF model runs kernels/loop.py's plant_advance (numba where installed); with that path
    off, the objects' RK4 on Fossen6DOFModel.deriv. Ten steps from a random state, wrench, current and fin angles,
    slow or fast enough for sub-steps: the same states bit for bit and the same sub-step count."""
    from auv_fsmc.core.disturbances import ConstantDisturbance, Current
    rng = np.random.default_rng(seed)
    v = REMUS if vehicle == "remus100" else PAPER
    x0 = tuple(float(a) for a in np.concatenate([rng.normal(size=3), rng.uniform(-0.4, 0.4, 3),
                                                  rng.normal(size=6) * (3.0 if fast else 0.5)]))
    tau = tuple(float(a) for a in rng.normal(size=6) * (5.0 if vehicle == "remus100" else 50.0))
    dist = SinusoidDisturbance() if sinusoid else ConstantDisturbance(tuple(float(a) for a in rng.normal(size=6)))
    vc = tuple(float(a) for a in rng.normal(size=3) * 0.3)
    plants = [Plant(Fossen6DOFModel(v), 0.1, x0, dist, Current(vc)) for _ in range(2)]
    plants[1]._advance = None                      # the objects' path
    if v.fins:                                     # the fins' mean angles over the step, as step_thrust sets them
        plants[0]._delta = plants[1]._delta = tuple(float(a) for a in rng.uniform(-0.2, 0.2, len(v.fins)))
    for _ in range(10):
        a, b = plants[0].step(tau), plants[1].step(tau)
        assert a == b
    assert plants[0].x == plants[1].x and plants[0].substeps == plants[1].substeps
    assert plants[0].t == plants[1].t
