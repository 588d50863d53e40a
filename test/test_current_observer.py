"""The water-relative velocity observer (core/current_observer.py): its steady states by hand, its limits, and
its estimate of a real current on the 6-DOF REMUS in closed loop."""
import math

import numpy as np
import pytest

from auv_fsmc.core.current_observer import CurrentObserver
from auv_fsmc.core.guidance import Reference
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import simulate_hold
from auv_fsmc.core.vehicle import SemiDecoupled

SEMI = SemiDecoupled(m_u=31.4, m_v=66.0, m_w=66.0, m_r=8.33, c_u=66.0, c_v=31.4, c_r=34.6, d_u=1.62, d_v=1310.0,
                     d_w=131.0, d_r=94.0)


def settle(obs, u, v, psi, X, t=600.0, dt=0.1):
    for _ in range(int(t / dt)):
        out = obs.update(u, v, 0.0, psi, X, 0.0, dt)
    return out


@pytest.mark.parametrize("f", [1.0, 0.7, 1.3])
def test_straight_flight_with_a_drag_error_biases_the_along_track_current_as_computed_by_hand(f):
    """Heading north at 1.2 m/s over ground with X = 1.62 * 1.0^2 N: the water speed is 1.0, the current 0.2 north.
    A drag estimate f d_u puts the model's speed at 1.0 / sqrt(f), so the along-track current reads
    1.2 - 1/sqrt(f); the current across the hull (0.1 east here) is exact whatever f."""
    obs = CurrentObserver(SemiDecoupled(**{**SEMI.__dict__, "d_u": 1.62 * f}))
    u_r, v_r = settle(obs, 1.2, 0.1, 0.0, 1.62)
    assert u_r == pytest.approx(1.0 / math.sqrt(f), rel=1e-6)
    assert obs.current[0] == pytest.approx(1.2 - 1.0 / math.sqrt(f), abs=1e-6)
    assert obs.current[1] == pytest.approx(0.1, abs=1e-6) and v_r == pytest.approx(0.0, abs=1e-6)


def test_the_current_is_held_in_ned_while_the_vehicle_turns_its_heading():
    """The same current seen from heading east: the body's ground velocity is (u_r + V_E, -V_N)."""
    obs = CurrentObserver(SEMI)
    settle(obs, 1.0 + 0.1, -0.2, math.pi / 2, 1.62)
    assert obs.current == pytest.approx((0.2, 0.1), abs=1e-6)


def test_the_model_is_driven_by_the_force_the_thrusters_can_give():
    """A command of -6 N on a propeller that gives -2 N at most: the model decelerates at -2 N, not -6 N (the REMUS's
    commands beyond its reverse thrust, which the old observer read as a current)."""
    obs = CurrentObserver(SEMI, thrust=(-2.0, 10.0, 0.0))
    obs.update(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1)            # first odometry: u_r = 1.0
    obs.update(1.0, 0.0, 0.0, 0.0, -6.0, 0.0, 0.1)
    assert obs.u_r == pytest.approx(1.0 + 0.1 * (-2.0 - 1.62) / 31.4, rel=1e-12)
    lagged = CurrentObserver(SEMI, thrust=(-2.0, 10.0, 1.0))
    lagged.update(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1)
    lagged.update(1.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.1)          # through a 1 s lag: 0.5 N after 0.1 s
    assert lagged.X == pytest.approx(0.5) and lagged.u_r == pytest.approx(1.0 + 0.1 * (0.5 - 1.62) / 31.4)


def test_an_implausible_current_is_bounded():
    obs = CurrentObserver(SEMI, v_max=1.0)
    settle(obs, 5.0, 0.0, 0.0, 1.62)
    assert math.hypot(*obs.current) == pytest.approx(1.0)


@pytest.mark.parametrize("current", [(0.0, 0.3), (0.3, 0.0), (-0.212, 0.212)])
def test_on_the_remus_in_closed_loop_it_finds_the_current(current):
    """The 6-DOF REMUS holding heading north at 1.5 m/s in a 0.3 m/s current: after 150 s the estimate is within
    0.03 m/s of the current across the hull and 0.1 m/s along it (the drag model is the vehicle file's; the
    fins' and the hull's drag in the model of the observer are Prestero's quadratic terms only)."""
    sc = Scenario.from_params_file(config_dir() / "remus_survey.yaml", {
        "plant_sim": {"current_ned": [*current, 0.0], "initial_velocity": [1.5, 0, 0, 0, 0, 0]}})
    plant, guidance, ctl = objs = sc.build()
    simulate_hold(sc, Reference(t=0.0, psi_d=0.0, r_d=0.0, z_d=3.0, z_dot_d=0.0, u_d=1.5), 150.0, objects=objs)
    est = np.array(ctl.observer.current)
    assert abs(est[1] - current[1]) < 0.03          # across the hull (heading north: east is across)
    assert abs(est[0] - current[0]) < 0.1
    assert ctl.water[0] == pytest.approx(1.5, abs=0.05)   # surge tracks the speed through the water (water.surge)


def test_restore_undoes_an_update_whole():
    """A law step that did not happen (NonFiniteLaw) puts the observer back as it was, its thrust lag too."""
    obs = CurrentObserver(SEMI, thrust=(-2.0, 10.0, 1.0))
    obs.update(1.0, 0.1, 0.0, 0.3, 0.0, 0.0, 0.1)
    obs.update(1.1, 0.1, 0.0, 0.3, 4.0, 0.0, 0.1)
    before = obs.state
    obs.update(1.2, 0.2, 0.05, 0.3, 8.0, 0.0, 0.1)
    assert obs.state != before
    obs.restore(before)
    assert obs.state == before
