"""Does the guidance's reference itself pass through every sphere? The geometry check that tells
a guidance failure from a control failure (issue #29; docs/results.md, "Failures by cause").

The guidance (core/guidance.py, the very object a run flies, with its reference model and speed
profile) is flown by a vehicle that follows its reference exactly: at each step of dt it takes
the reference's heading psi_d, depth z_d and speed u_d, and moves over ground by u_d along psi_d
(level, no sideslip, no current). A waypoint this vehicle misses is missed by the guidance, and a
controller that misses it too has not failed: the reference it was handed never went there. A
waypoint the ideal vehicle reaches and the real one misses is a control failure. The check starts
where the real run starts (position, heading, surge speed), one scenario after another, each as one kernel call
(kernels/loop.py's reference_loop through core/fastloop.py: the guidance's own step, compiled where numba is
installed: 200 REMUS campaign draws in 0.4 s against 2.2 s for the numpy batch of the guidance it replaced,
with the same misses).
"""
import math

from .fastloop import fly_reference


def reference_misses(scenarios, dt=None, t_max=None):
    """Per scenario, the waypoints (indices, as the run metrics' `waypoint_misses`) that a vehicle flying the
    guidance's reference exactly misses; and per scenario whether that vehicle finished the route. The
    scenarios must share their los_guidance parameters (a campaign's draws do: they differ in the plant and the
    controller only). dt, t_max: the first scenario's plant_sim dt and t_max unless given."""
    from .scenario import make_guidance
    g0 = scenarios[0].guidance
    if any(sc.guidance != g0 for sc in scenarios[1:]):
        raise ValueError("reference_misses: the scenarios' los_guidance parameters differ")
    p0 = scenarios[0].plant
    dt = float(dt if dt is not None else p0["dt"])
    t_max = float(t_max if t_max is not None else p0["t_max"])
    steps = int(math.floor(t_max / dt + 1e-9)) + 1
    misses, complete = [], []
    for sc in scenarios:
        p = sc.plant
        start = (*p["initial_position_ned"], p["initial_euler"][2], p["initial_velocity"][0])
        g = fly_reference(make_guidance(g0), start, dt, steps)
        misses.append([i for i, _ in g.misses])
        complete.append(bool(g.complete))
    return misses, complete


def cause(run_missed, guidance_missed):
    """A run's missed waypoints split by cause: (those the reference missed too, those it reached)."""
    gm = set(guidance_missed)
    return [i for i in run_missed if i in gm], [i for i in run_missed if i not in gm]
