"""The closed-loop poles of each DOF (core/gains.py) against the simulated loop, and the shipped
gains against the design rules they are documented with."""
import numpy as np
import pytest

from auv_fsmc.core.control import SlidingModeController
from auv_fsmc.core.gains import chatter_index, damping, design, phi_for_damping, poles, sum_eps0_sq
from auv_fsmc.core.guidance import Reference
from auv_fsmc.core.models import PaperModel
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.plant import Plant
from auv_fsmc.core.scenario import Scenario, controller_config
from auv_fsmc.core.vehicle import load_vehicle

S = sum_eps0_sq()
PAPER = config_dir() / "paper.yaml"
DOF = {"surge": (4, None), "heave": (6, 2), "yaw": (7, 3)}     # (velocity, position) in the paper model's state
MASS = {"surge": "m_u", "heave": "m_w", "yaw": "m_r"}


def simulated_poles(dof, mode="fsmc", dt=0.002, steps=5000):
    """The poles of the simulated loop: a small free response (tanh linear, no disturbance), the
    linear map between successive states fitted by least squares (exact for a linear loop), its
    eigenvalues z -> ln(z) / dt."""
    sc = Scenario.from_params_file(PAPER, {"fsmc_controller": {"mode": mode}})
    ctrl = SlidingModeController(controller_config(sc.controller))
    vel, pos = DOF[dof]
    x0 = [0.0] * 8
    x0[2], x0[vel] = 2.0, 0.0
    if pos is None:
        x0[vel] = 0.004
    else:
        x0[pos] += 0.01
    plant = Plant(PaperModel(load_vehicle(config_dir() / "vehicles/paper.yaml")), dt, tuple(x0))
    ref = Reference(0.0, 0.0, 0.0, 2.0, 0.0, 0.0)
    rows = []
    for _ in range(steps):
        nav = plant.measure()
        out = ctrl.step(nav, ref._replace(t=nav.t))
        st = out.dofs[dof]
        rows.append(([st.error] if pos is None else [st.error, plant.x[vel]]) + ([st.d_hat] if mode == "fsmc" else []))
        plant.step(out.tau)
    X = np.array(rows)
    A = np.linalg.lstsq(X[:-1], X[1:], rcond=None)[0].T
    return sorted(np.log(np.linalg.eigvals(A).astype(complex)) / dt, key=lambda p: (p.real, p.imag))


@pytest.mark.parametrize("mode", ["fsmc", "smc_tanh"])
@pytest.mark.parametrize("dof", ["surge", "heave", "yaw"])
def test_the_poles_are_those_of_the_simulated_loop(dof, mode):
    sc = Scenario.from_params_file(PAPER)
    c = sc.controller
    m = getattr(load_vehicle(config_dir() / "vehicles/paper.yaml").semi, MASS[dof])
    lam = c.get(f"{dof}.lam") if dof != "surge" else None
    want = poles(m, c[f"{dof}.k"], c[f"{dof}.phi"], c[f"{dof}.theta"], S, lam, adaptive=mode == "fsmc")
    got = simulated_poles(dof, mode)
    np.testing.assert_allclose(np.array(got), np.array(want), rtol=0.03, atol=0.01)


def test_the_shipped_gains_are_damped_and_do_not_chatter():
    """Every pole of every DOF with zeta >= 0.7, nominal and with the 20 % inertia mismatch of the
    disturbed case; k dt / (m phi) < 2 under the 0.1 s hold."""
    v = load_vehicle(config_dir() / "vehicles/paper.yaml").semi
    for params in ("paper.yaml", "paper_disturbed.yaml"):
        sc = Scenario.from_params_file(config_dir() / params)
        c, dt = sc.controller, sc.plant["dt"]
        for dof in DOF:
            m_true = getattr(v, MASS[dof])
            lam = c.get(f"{dof}.lam") if dof != "surge" else None
            for p in poles(m_true, c[f"{dof}.k"], c[f"{dof}.phi"], c[f"{dof}.theta"], S, lam):
                assert p.real < 0 and damping(p) >= 0.7, (params, dof, p)
            assert chatter_index(m_true * c["estimate_scale.inertia"], c[f"{dof}.k"], c[f"{dof}.phi"], dt) < 2
        six = load_vehicle(config_dir() / "vehicles/paper.yaml").six
        for j, dof in ((3, "roll"), (4, "pitch")):                       # on the 6-DOF vehicle
            m_true = six.inertia[j - 3, j - 3] + six.M_A[j, j]
            for p in poles(m_true, c[f"{dof}.k"], c[f"{dof}.phi"], c[f"{dof}.theta"], S, c[f"{dof}.lam"]):
                assert p.real < 0 and damping(p) >= 0.7, (params, dof, p)
            assert chatter_index(m_true * c["estimate_scale.inertia"], c[f"{dof}.k"], c[f"{dof}.phi"], dt) < 2


def test_the_heave_gains_follow_their_rule_and_the_old_ones_were_under_damped():
    """Heave: theta kept (natural frequency 1.41 rad/s), phi for zeta = 0.85; the old phi = 0.1
    gave -0.66 +- 1.25j (zeta 0.47)."""
    c = Scenario.from_params_file(PAPER).controller
    assert c["heave.phi"] == pytest.approx(phi_for_damping(226.0, c["heave.k"], c["heave.theta"], 0.85, S), abs=5e-4)
    (p, _, _) = poles(226.0, 30.0, 0.1, 710.0, S, 0.5)
    assert (p.real, abs(p.imag), damping(p)) == (pytest.approx(-0.664, abs=1e-3), pytest.approx(1.246, abs=1e-3),
                                                 pytest.approx(0.47, abs=0.01))
    phi, theta = design(226.0, 30.0, 1.5, 0.85, S)
    assert [damping(q) for q in poles(226.0, 30.0, phi, theta, S)] == pytest.approx([0.85, 0.85])
