"""LOS guidance (eq. 4-7): geometry, steering direction, switching rules, validation."""
import math

import pytest

from auv_fsmc.core.errors import ConfigError
from auv_fsmc.core.guidance import LOSGuidance, validate_waypoints
from helpers import nav

DIAG = [(0.0, 0.0, 0.0), (10.0, 10.0, 2.0), (20.0, 0.0, 2.0)]


def test_on_the_path_heading_is_the_path_angle():
    g = LOSGuidance(DIAG, lookahead=3.0, acceptance_radius=1.0)
    ref = g.update(nav(x=3.0, y=3.0, z=0.6, psi=math.pi / 4, u=1.0))
    assert ref.psi_d == pytest.approx(math.pi / 4)          # alpha_k = atan2(10, 10), eq. 4
    assert ref.cross_track == pytest.approx(0.0, abs=1e-12)
    assert ref.r_d == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("offset", [-5.0, -0.5, 0.5, 5.0])
def test_off_the_path_it_steers_back(offset):
    """A vehicle to port/starboard of the leg gets a course towards the leg: eq. 5."""
    g = LOSGuidance([(0, 0, 0), (100, 0, 0)], lookahead=4.0, acceptance_radius=1.0)
    ref = g.update(nav(x=10.0, y=offset, psi=0.0, u=1.0))
    assert ref.cross_track == pytest.approx(offset)
    assert ref.psi_d == pytest.approx(math.atan(-offset / 4.0))
    assert math.copysign(1, ref.psi_d) == -math.copysign(1, offset)   # y > 0 (east): steer north-west
    # approaching the path laterally, the desired heading unwinds: chi_d' = -Delta e' / (Delta^2 + e^2)
    ref2 = g.update(nav(t=0.1, x=10.0, y=offset, psi=-math.copysign(math.pi / 2, offset), u=1.0))
    assert ref2.r_d == pytest.approx(-4.0 * (-math.copysign(1, offset)) / (16.0 + offset ** 2))


def test_sideslip_is_removed_and_guarded_at_low_speed():
    g = LOSGuidance([(0, 0, 0), (100, 0, 0)], 4.0, 1.0, min_speed=0.2)
    ref = g.update(nav(x=10.0, u=1.0, v=0.2))
    assert ref.psi_d == pytest.approx(-math.asin(0.2 / math.hypot(1.0, 0.2)))   # eq. 6
    assert g.update(nav(x=10.0, u=0.0, v=0.05)).psi_d == 0.0                     # U < U_min: beta = 0
    assert math.isfinite(g.update(nav(x=10.0, u=0.0, v=0.0)).psi_d)


def test_sphere_of_acceptance_switches_legs_and_records_arrivals():
    g = LOSGuidance(DIAG, 3.0, 1.0)
    assert g.update(nav(t=1.0, x=9.5, y=9.2, z=2.0)).target == 2        # 0.58 m from wp 1: accepted, next is wp 2
    assert g.arrivals == [(1.0, 1)] and g.k == 1
    ref = g.update(nav(t=2.0, x=10.0, y=10.0, z=2.0))
    assert ref.psi_d == pytest.approx(-math.pi / 4)                      # now on leg 2


def test_sphere_uses_depth_too():
    g = LOSGuidance(DIAG, 3.0, 1.0)
    g.update(nav(x=9.4, y=9.4, z=0.0))    # 0.85 m from wp 1 horizontally, 2 m too shallow: eq. 7 is 3-D
    assert g.k == 0 and g.arrivals == []
    g.update(nav(t=1.0, x=9.4, y=9.4, z=1.8))
    assert g.k == 1


def test_passing_a_waypoint_outside_its_sphere_is_a_miss_not_an_arrival():
    g = LOSGuidance([(0, 0, 0), (10, 0, 0), (20, 0, 0)], 3.0, 0.5)
    g.update(nav(x=5.0, y=3.0))
    assert g.k == 0
    ref = g.update(nav(t=1.0, x=10.2, y=3.0))    # 3 m abeam of wp 1, across the plane through it
    assert g.k == 1 and g.arrivals == []        # it moves on, but wp 1 was never entered
    assert g.misses == [(1, pytest.approx(math.hypot(0.2, 3.0)))]     # the closest approach
    assert (ref.reached, ref.missed, ref.miss_distance) == (0, 1, pytest.approx(math.hypot(0.2, 3.0)))
    g.update(nav(t=10.0, x=19.8, y=0.1))
    assert g.complete and g.outcome == "complete_with_misses" and g.arrivals == [(10.0, 2)]


def test_mission_completes_at_the_last_waypoint_with_zero_speed():
    g = LOSGuidance([(0, 0, 0), (10, 0, 1)], 3.0, 1.0, cruise_speed=1.5)
    assert g.update(nav(x=2.0, z=0.2)).u_d == 1.5
    ref = g.update(nav(t=9.0, x=9.6, z=1.0))
    assert ref.complete and ref.u_d == 0.0 and ref.z_d == 1.0 and g.complete


def test_depth_is_interpolated_along_the_leg():
    g = LOSGuidance([(0, 0, 0), (10, 0, 4)], 3.0, 1.0)
    ref = g.update(nav(x=2.5, u=1.0))
    assert ref.z_d == pytest.approx(1.0)
    assert ref.z_dot_d == pytest.approx(0.4)     # dz/ds * s'


def test_vertical_leg_keeps_heading():
    g = LOSGuidance([(0, 0, 0), (10, 0, 0), (10, 0, 5), (0, 0, 5)], 3.0, 1.0)
    g.update(nav(t=0.0, x=9.5))
    ref = g.update(nav(t=0.1, x=10.0, z=1.0))
    assert g.k == 1 and ref.psi_d == pytest.approx(0.0) and ref.z_d == 5.0


@pytest.mark.parametrize("flat,match", [
    ([0, 0, 0, 1, 1], "multiple of 3"),
    ([0, 0, 0], "at least 2"),
    ([0, 0, 0, 0, 0, 0], "zero length"),
    ([0, 0, 0, float("nan"), 0, 0], "finite"),
])
def test_bad_waypoints_are_rejected(flat, match):
    with pytest.raises(ConfigError, match=match):
        validate_waypoints(flat)


def test_acceptance_radius_larger_than_a_leg_is_rejected():
    with pytest.raises(ConfigError, match=r"acceptance_radius = 3.0 .* leg 1 is 2.828"):
        validate_waypoints([0, 0, 0, 2, 0, 2, 25, 0, 3], acceptance_radius=3.0)


def _cross_track_tail(sigma, min_speed_sideslip):
    from auv_fsmc.core.scenario import Scenario
    from auv_fsmc.core.simulator import simulate
    sc = Scenario.from_params_file(None, {
        "plant_sim": {"current_ned": [0.0, 0.3, 0.0]},
        "los_guidance": {"waypoints": [0.0, 0.0, 1.0, 400.0, 0.0, 1.0], "ilos_sigma": sigma,
                         "min_speed_sideslip": min_speed_sideslip}})
    res = simulate(sc, t_max=250.0)
    return abs(res.ref[-300:, 7]).max()


def test_sideslip_compensation_or_ilos_removes_a_cross_current_offset():
    """A 0.3 m/s cross current: heading control without the crab angle (beta off) keeps a
    cross-track offset e = -Delta tan(asin(0.3/U))-ish; eq. 6 with the measured ground-velocity
    sway removes it, and so does integral LOS when beta is not available."""
    assert _cross_track_tail(0.0, 100.0) > 0.5     # plain LOS, beta off: steady offset
    assert _cross_track_tail(0.0, 0.2) < 0.02      # eq. 6 compensates the crab angle
    assert _cross_track_tail(0.3, 100.0) < 0.05    # ILOS, beta off
