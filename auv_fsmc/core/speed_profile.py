"""The desired speed along a route: cruise, or slowed where the route needs it.

`cruise` (the paper): u_d = U on every leg. `route`: each waypoint gets a speed u_wp that the
vehicle should not exceed when it gets there, and the set-point is the braking curve towards it,

  u_set = min(U, max(u_min, sqrt(u_wp^2 + 2 a max(d - R/2, 0))))
                                     (d: horizontal distance to the waypoint, R: acceptance radius)

(the speed u_wp is reached half a sphere radius short of the waypoint, so the lag of the speed
loop does not carry the vehicle through and beyond the sphere), reduced while the vehicle
does not point where it is asked to (u_set cos(psi_set - psi), floored
at u_min), so a reversal is turned on the spot rather than at cruise speed. The floor u_min
keeps the vehicle moving until it is inside the sphere: with u_wp = 0 it would otherwise creep
towards the waypoint for ever.

u_wp: 0 at the last waypoint and before a vertical leg; for a turn of deflection angle
Delta_alpha (between the courses of the legs in and out), the speed at which a turn at rate
r_turn (radius rho = u / r_turn) started at the waypoint ends at most `excursion` from the new
leg: a circle tangent to the old leg at the waypoint is rho (1 - cos Delta_alpha) off the new
leg's line when it has turned onto its course, so

  u_wp = r_turn e_max / (1 - cos Delta_alpha)   (capped by U; a straight waypoint is not slowed).

On a vertical leg (no horizontal extent) the vehicle holds its position along the course of
the previous leg, u_set = clip(k_hold s_go, -u_min, u_min), s_go the along-course distance
still to the waypoint, while the depth changes.

A sloped leg is flown no faster than its depth can follow: u <= w_max L / |dz| (w_max the climb
rate, L and dz the leg's horizontal length and depth change), and the waypoint before it is
approached at that speed.

The braking curve's own rate, du/dt = a d' / u (d' the closing rate), is handed to the
reference model as feed-forward, so the filtered speed follows the curve instead of lagging it.
The per-step equations are kernels/los.py's (braking, los_setpoints); this module plans the route.
"""
import math
from dataclasses import dataclass

from .angles import wrap_pi


@dataclass(frozen=True)
class SpeedProfile:
    """Limits of the route speed profile (see the module docstring)."""
    decel: float = 0.1          # a [m/s^2]
    min_speed: float = 0.2      # u_min [m/s]
    turn_rate: float = 0.2      # r_turn [rad/s]
    excursion: float = 2.0      # e_max [m]
    hold_gain: float = 0.2      # k_hold [1/s]
    climb_rate: float = 0.4     # w_max [m/s]


def leg_speed_caps(legs, profile):
    """The fastest horizontal speed on each leg at which its depth change can be followed."""
    out = []
    for leg in legs:
        dz = abs(leg.z1 - leg.z0)
        out.append(math.inf if leg.L_inv == 0.0 or dz < 1e-9 else profile.climb_rate * leg.L / dz)
    return out


def waypoint_speeds(legs, profile):
    """u_wp [m/s] at the end of each leg (before the cap by the cruise speed): inf where the
    route does not ask to slow down."""
    out, caps = [], leg_speed_caps(legs, profile)
    for i, leg in enumerate(legs):
        nxt = legs[i + 1] if i + 1 < len(legs) else None
        if nxt is None or nxt.L_inv == 0.0:          # the last waypoint, or a vertical leg next
            out.append(0.0)
        elif leg.L_inv == 0.0:                       # the end of a vertical leg: approached vertically
            out.append(math.inf)
        else:
            c = 1.0 - math.cos(wrap_pi(nxt.alpha - leg.alpha))
            out.append(min(caps[i + 1], math.inf if c < 1e-9 else profile.turn_rate * profile.excursion / c))
    return out
