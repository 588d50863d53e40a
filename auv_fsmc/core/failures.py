"""What counts as a failed run: one definition for the mission runner, the simulator, the
report, the campaign and the study.

A run fails for each of these reasons that applies (all are counted, not only the first):

| reason | when |
|---|---|
| `missed_waypoint` | a waypoint was passed outside its sphere of acceptance (by the true track where recorded) |
| `not_complete` | the route was not finished within the run's time limit |
| `circling` | a leg's net heading change went beyond the guidance's `circling_angle` |
| `non_finite` | any step had a non-finite error or command |
| `saturation` | a DOF's command was at its limit for more than `max_saturated_share` of the run |
| `tracking_<dof>` | a DOF's steady-state RMS error above its bound (`tracking_bound`) |
| `tracking_path` | legs too short for a steady sample: RMS distance from the path above R (`path_bound`) |
| `attitude` | max \\|roll\\| or \\|pitch\\| above `max_attitude` (vehicles that roll and pitch) |
| `surfaced` | the vehicle rose above the surface by more than `surface_margin` |

The bounds are those of a survey AUV's tracking specification: speed within 0.1 m/s, depth
within 0.25 m and heading within 0.1 rad (5.7°) RMS in steady state (core/metrics.py), the
actuators at their limits at most 5 % of the time, |roll|, |pitch| at most 0.5 rad. The steady state needs a leg
longer than the settling window; the legs shorter than that (a dense, planner-style route's) are
judged on their distance from the path instead, on average within the sphere's radius. Where
the metrics carry the true state (a simulator's ground truth), every reason is judged on it.
"""
import math
from dataclasses import dataclass, field

from .metrics import DOF_NAMES

REASONS = ("missed_waypoint", "not_complete", "circling", "non_finite", "saturation",
           *(f"tracking_{d}" for d in DOF_NAMES), "tracking_path", "attitude", "surfaced")


@dataclass(frozen=True)
class FailureCriteria:
    max_saturated_share: float = 0.05
    tracking_bound: dict = field(default_factory=lambda: {"surge": 0.1, "heave": 0.25, "yaw": 0.1})  # steady RMS
    max_attitude: float = 0.5        # rad
    surface_margin: float = 0.5      # m above the surface (depth < -margin)
    path_bound: float | None = None  # m, RMS distance from the path; None: the route's acceptance radius

    def describe(self):
        b = self.tracking_bound
        path = "the acceptance radius" if self.path_bound is None else f"{self.path_bound:g} m"
        return (f"a missed waypoint, not complete in t_max, circling, any non-finite value, a DOF saturated more "
                f"than {self.max_saturated_share:.0%} of the run, steady RMS above {b['surge']:g} m/s (surge), "
                f"{b['heave']:g} m (heave) or {b['yaw']:g} rad (yaw), on legs too short for a steady sample an RMS "
                f"distance from the path above {path}, "
                f"|roll| or |pitch| above {self.max_attitude:g} rad, or more than {self.surface_margin:g} m above "
                "the surface; judged on the true state where it was recorded")


DEFAULT = FailureCriteria()


def failure_reasons(m, criteria=DEFAULT):
    """The reasons (REASONS order) why the run with metrics `m` failed; empty if it succeeded."""
    out = []
    if m.get("waypoint_misses"):
        out.append("missed_waypoint")
    if not m.get("complete", False):
        out.append("not_complete")
    if m.get("circling", False):
        out.append("circling")
    if m.get("non_finite_steps", 0):
        out.append("non_finite")
    if any(m[d].get("saturated_share", 0.0) > criteria.max_saturated_share for d in DOF_NAMES):
        out.append("saturation")
    if m.get("steady_steps", 0):          # a run without a steady sample is not judged on tracking
        out += [f"tracking_{d}" for d in DOF_NAMES if not (m[d]["rms_steady"] <= criteria.tracking_bound[d])]
    path = m.get("path_error_rms_short_legs", math.nan)
    bound = criteria.path_bound if criteria.path_bound is not None else m.get("acceptance_radius", math.inf)
    if not math.isnan(path) and not (path <= bound):   # a run without a counted sample is not judged on it
        out.append("tracking_path")
    if "max_abs_roll" in m and not (max(m["max_abs_roll"], m["max_abs_pitch"]) <= criteria.max_attitude):
        out.append("attitude")
    if "min_depth" in m and not (m["min_depth"] >= -criteria.surface_margin):
        out.append("surfaced")
    return out


def succeeded(m, criteria=DEFAULT):
    """Every waypoint reached inside its sphere and none of the other reasons."""
    return not failure_reasons(m, criteria)


def verdict(m, criteria=DEFAULT, failed="FAILED"):
    """'succeeded', or '<failed>: reason, reason' (the report, the CLIs and the study say it so)."""
    reasons = failure_reasons(m, criteria)
    return "succeeded" if not reasons else f"{failed}: " + ", ".join(reasons)


def measured_view(m):
    """The metrics as the odometry told them: m with the figures kept under "measured" (per DOF, the
    guidance's waypoint verdicts, attitude) in place of the true state's, and without the track's
    figures, which are the truth's; m itself when it was judged on the odometry."""
    mm = m.get("measured")
    if not mm:
        return m
    v = {k: x for k, x in m.items() if k not in ("path_error_rms", "path_error_max", "spheres", "sphere_margin_min")}
    v.update(mm)
    v["judged_on"] = "odometry"
    return v
