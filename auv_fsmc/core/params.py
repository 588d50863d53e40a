"""Parameter schemas of the three nodes, and their validation.

One schema per node: name, default, type, description, allowed range or choices, and
whether it may change at run time. The ROS adapters turn each `Spec` into a
ParameterDescriptor; the core validates the same specs when it reads a params file, so
a bad value gives the same message everywhere: it names the parameter, the value and
what is allowed.
"""
import copy
import functools
import math
from dataclasses import dataclass
from pathlib import Path

import yaml

from .control import MODES
from .disturbances import PAPER_AMPLITUDE, PAPER_OMEGA, PAPER_PHASE
from .config_file import read_yaml
from .errors import ConfigError, closest
from .fuzzy import PAPER_CENTRES, PAPER_SIGMA
from .sensors import STATE as NAV_STATE

INF = math.inf


@dataclass(frozen=True)
class Spec:
    name: str
    default: object
    description: str
    lo: float | None = None        # numeric lower bound
    hi: float | None = None        # numeric upper bound
    lo_open: bool = False          # lower bound excluded (> lo)
    choices: tuple | None = None
    length: int | None = None      # exact length of an array
    read_only: bool = True
    items: str = "float"           # element type of an array default: float, str or bool
    inf_ok: bool = False           # a float may be +inf (a gate that never closes)

    @functools.cached_property
    def kind(self):
        """The value's type: bool, int, float, str, str_array, bool_array or float_array (from the default)."""
        d = self.default
        if isinstance(d, bool):
            return "bool"
        if isinstance(d, int):
            return "int"
        if isinstance(d, float):
            return "float"
        if isinstance(d, str):
            return "str"
        if isinstance(d, (list, tuple)):
            return {"str": "str_array", "bool": "bool_array"}.get(self.items, "float_array")
        raise TypeError(d)

    def allowed(self):
        if self.choices:
            return f"one of {list(self.choices)}"
        parts = []
        if self.length is not None:
            parts.append(f"a list of {self.length} finite numbers" + (" each" if self.lo is not None else ""))
        elif self.kind == "float_array":
            parts.append("a list of finite numbers")
        elif self.kind == "str_array":
            parts.append("a list of strings")
        if self.kind == "bool_array":
            parts = [f"a list of {self.length} true/false"]
        if self.lo is not None:
            parts.append(f"{'>' if self.lo_open else '>='} {self.lo:g}")
        if self.hi is not None and self.hi != INF:
            parts.append(f"<= {self.hi:g}")
        if not parts:
            parts.append("finite" if self.kind in ("float", "int") else f"a {self.kind}")
        if self.inf_ok:
            parts.append("or inf")
        return ", ".join(parts)

    def check(self, value):
        """The value converted to the spec's type, or ConfigError."""
        def bad():      # the message only for a value refused (a campaign checks about 180 values a draw)
            return ConfigError(f"parameter {self.name} = {value!r} is not allowed: must be {self.allowed()}")

        kind = self.kind
        if kind == "str":
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise bad()
            return value
        if kind == "bool":
            if not isinstance(value, bool):
                raise bad()
            return value
        if kind == "str_array":
            if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
                raise bad()
            return [str(v) for v in value]
        if kind == "bool_array":
            if not isinstance(value, (list, tuple)) or not all(isinstance(v, bool) for v in value) or (
                    self.length is not None and len(value) != self.length):
                raise bad()
            return [bool(v) for v in value]
        if kind == "float_array":
            if not isinstance(value, (list, tuple)) or not all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value):
                raise bad()
            if self.length is not None and len(value) != self.length:
                raise bad()
            if (self.lo is not None and min(value, default=0.0) < self.lo) or (
                    self.hi is not None and max(value, default=0.0) > self.hi):
                raise bad()
            return [float(v) for v in value]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad()
        if kind == "int" and (not float(value).is_integer()):
            raise bad()
        v = int(value) if kind == "int" else float(value)
        if not math.isfinite(v) and not (self.inf_ok and v == INF):
            raise bad()
        if self.lo is not None and (v < self.lo or (self.lo_open and v == self.lo)):
            raise bad()
        if self.hi is not None and v > self.hi:
            raise bad()
        return v


def _pos(name, default, desc, hi=INF, read_only=True, lo=None):
    if lo is not None:   # a meaningful lower bound instead of > 0
        return Spec(name, float(default), desc, lo=lo, hi=hi, read_only=read_only)
    return Spec(name, float(default), desc, lo=0.0, hi=hi, lo_open=True, read_only=read_only)


def _nonneg(name, default, desc, hi=INF, read_only=True):
    return Spec(name, float(default), desc, lo=0.0, hi=hi, read_only=read_only)


# guidance and controller: core.stamps.StampGate
MAX_STAMP_JUMP = _pos("max_stamp_jump", 10.0, "an odometry stamp further ahead of the last one than this is "
                      "rejected as implausible; 10 rejected stamps in a row that agree with each other are adopted "
                      "(a restarted source) [s]", hi=1e6)

# every node's subscriptions: nodes/inputs.py
INPUT_QOS = Spec("input_qos", "auto", "reliability of the node's subscriptions: auto meets what the publishers offer "
                 "(reliable while every publisher is reliable, as the package's own nodes are, so lock-step loses "
                 "nothing; best effort as soon as one offers best effort, as most vehicle drivers do); reliable or "
                 "best_effort fix it, and a publisher that cannot be matched is an ERROR on diagnostics",
                 choices=("auto", "reliable", "best_effort"))

# every node that reads or writes poses, twists and wrenches: core/frames.py CONVENTIONS
FRAME_CONVENTION = Spec("frame_convention", "enu_flu", "axes of poses, twists and wrenches on the wire: enu_flu "
                        "(REP-103: world ENU, body FLU) or ned_frd (world NED, body FRD, as NED stacks and many "
                        "marine drivers use; name the frames as they do, e.g. world_frame odom_ned, body_frame "
                        "base_link_frd)", choices=("enu_flu", "ned_frd"))

PLANT = (
    Spec("model", "paper", "vehicle model: the paper's semi-decoupled model (eq. 8) or the 6-DOF vectorial model (eq. 1-2)",
         choices=("paper", "fossen6dof")),
    Spec("vehicle_file", "vehicles/paper.yaml", "vehicle parameter YAML; relative paths are under the package's config/"),
    Spec("actuation", "wrench", "wrench: apply cmd_wrench as commanded (clipped to the vehicle's actuator_limits); "
         "thrusters: the vehicle file's thrusters follow thruster_cmd (first-order lag, rate and thrust limits; "
         "thruster_allocator turns cmd_wrench into it); thrusters_and_fins: also the vehicle file's fins follow "
         "fin_cmd (servo angle, rate and lag) and their lift acts through the 6-DOF model",
         choices=("wrench", "thrusters", "thrusters_and_fins")),
    _pos("dt", 0.1, "integration step and odometry period [s] (RK4, wrench held); at most 1 s: guidance and "
         "control act once per step, and beyond 1 s neither the sampled sliding mode (k dt / (m phi) < 2) nor the "
         "LOS can hold a vehicle", hi=1.0),
    Spec("time_mode", "lockstep", "lockstep: step when the command for the last odometry arrives; realtime: wall timer",
         choices=("lockstep", "realtime")),
    _pos("real_time_factor", 1.0, "realtime mode: simulated seconds per wall second", hi=1000.0),
    _pos("command_timeout", 1.0, "lockstep: wall seconds to wait for cmd_wrench before applying zero wrench "
         "(from the second step on; the first waits without limit); "
         "realtime: age after which a command is stale [s]", hi=3600.0),
    _pos("t_max", 600.0, "simulated time after which the plant stops stepping [s]", hi=1e7),
    Spec("disturbance", "none", "external force model: none, or the paper's sinusoids (section V)",
         choices=("none", "paper")),
    Spec("disturbance_amplitude", list(PAPER_AMPLITUDE), "sinusoid amplitudes, FRD (X, Y, Z [N], K, M, N [N m]); "
         "each within +-1000, a few times any shipped vehicle's actuator limits (beyond, a run measures nothing)",
         length=6, lo=-1e3, hi=1e3),
    _nonneg("disturbance_omega", PAPER_OMEGA, "sinusoid angular frequency [rad/s]"),
    Spec("disturbance_phase", PAPER_PHASE, "sinusoid phase [rad]", lo=-10.0, hi=10.0),
    Spec("current_ned", [0.0, 0.0, 0.0], "mean water current, NED [m/s]", length=3),
    _nonneg("current_mu", 0.0, "Gauss-Markov current: inverse time constant [1/s] (0 = constant current)"),
    _nonneg("current_sigma", 0.0, "Gauss-Markov current: stationary standard deviation per horizontal axis [m/s]"),
    _nonneg("noise_position", 0.0, "odometry noise, position standard deviation [m]"),
    _nonneg("noise_angle", 0.0, "odometry noise, attitude standard deviation [rad]"),
    _nonneg("noise_velocity", 0.0, "odometry noise, linear velocity standard deviation [m/s]"),
    _nonneg("noise_rate", 0.0, "odometry noise, angular rate standard deviation [rad/s]"),
    Spec("seed", 0, "seed of the current and noise processes", lo=0, hi=2**31 - 1),
    Spec("initial_position_ned", [0.0, 0.0, 0.0], "initial position, NED [m]", length=3),
    Spec("initial_euler", [0.0, 0.0, 0.0], "initial roll, pitch, yaw, NED/FRD [rad]", length=3),
    Spec("initial_velocity", [0.0] * 6, "initial body velocity u, v, w [m/s], p, q, r [rad/s], FRD", length=6),
    Spec("world_frame", "world", "frame_id of odometry poses (ENU)"),
    Spec("body_frame", "base_link", "child_frame_id of odometry twists (FLU)"),
    Spec("min_subscribers", 0, "lock-step: publish the first odom only once it has this many subscribers", lo=0,
         hi=1000),
    Spec("odometry_output", "odom", "odom: the state (with the noise_* errors) on odom, and the truth on pose_gt when "
         "noisy; truth_only: the true state on pose_gt alone, a navigation filter publishing odom (navigation in the "
         "loop: nav_sensors.enabled needs it)", choices=("odom", "truth_only")),
    FRAME_CONVENTION,
    INPUT_QOS,
)

PAPER_WAYPOINTS = [0.0, 0.0, 0.0, 2.0, 0.0, 2.0, 25.0, 0.0, 3.0, 47.0, 0.0, 1.0, 100.0, 0.0, 0.0, 40.0, 0.0, 2.0]

def _refmodel_specs(dof, omega, rate_max, accel_max, rate_unit, accel_unit):
    what = f"reference.{dof}"
    return (
        _pos(f"{what}.omega", omega, f"{dof} reference model: natural frequency [rad/s]; 0.01-10", lo=0.01, hi=10.0),
        _pos(f"{what}.zeta", 1.0, f"{dof} reference model: relative damping; 0.1-5", lo=0.1, hi=5.0),
        _pos(f"{what}.rate_max", rate_max, f"{dof} reference model: rate limit [{rate_unit}]; 0.001-100 (below, "
             "the reference never gets anywhere)", lo=1e-3, hi=100.0),
        _pos(f"{what}.accel_max", accel_max, f"{dof} reference model: acceleration limit [{accel_unit}]; 0.001-100",
             lo=1e-3, hi=100.0),
    )


GUIDANCE = (
    Spec("waypoints", list(PAPER_WAYPOINTS), "route as a flat list [x1, y1, z1, x2, ...], NED [m]"),
    Spec("start_waypoint", 1, "the first waypoint flown to, numbered as guidance/status's target (1: the whole "
         "route; to resume a route after los_guidance restarted, the last target its status reported)", lo=1,
         hi=100000),
    _pos("lookahead", 4.0, "LOS look-ahead distance Delta [m] (eq. 5); at least 0.1 m (Fossen advises 1.5-2.5 "
         "vehicle lengths; below, eq. 5 is a bang-bang heading command and its rate overflows)", read_only=False,
         lo=0.1, hi=1e4),
    _pos("acceptance_radius", 1.0, "radius R of the sphere of acceptance [m] (eq. 7)"),
    Spec("waypoint_capture", True, "bound eq. 5's look-ahead by what is left of the leg, clip(L - s, R, lookahead), "
         "so the leg's last look-ahead aims at the waypoint itself (core/guidance.py); false: the paper's eq. 5 to the "
         "end of every leg, which on a leg shorter than the look-ahead can pass the waypoint off its sphere"),
    _nonneg("arrival_margin", 0.0, "a waypoint counts as reached once the odometry is within acceptance_radius - "
            "arrival_margin (must be smaller than acceptance_radius) [m]; with navigation in the loop about 3 standard "
            "deviations of the filter's position, so that the true vehicle is inside the sphere when guidance turns",
            hi=1e3),
    _pos("cruise_speed", 1.0, "desired surge speed [m/s]", hi=20.0, read_only=False),
    _nonneg("ilos_sigma", 0.0, "integral LOS gain (0 = plain LOS); at most 10 (typical 0.1-1: beyond, the "
         "integral saturates eq. 5 and the vehicle never settles on the path)", hi=10.0),
    _pos("min_speed_sideslip", 0.2, "speed below which the sideslip correction beta = asin(v/U) is off [m/s]"),
    Spec("reference_model", "third_order", "third_order: the LOS set-points are smoothed by Fossen's third-order "
         "reference model with rate and acceleration limits (core/refmodel.py), which hands the controller "
         "accelerations too; none: the paper's raw LOS (steps at waypoint switches, accelerations zero)",
         choices=("third_order", "none")),
    *_refmodel_specs("heading", 0.5, 0.2, 0.1, "rad/s", "rad/s^2"),
    _pos("reference.heading.hysteresis", 0.3, "a heading change within this of a half turn keeps the turn "
         "direction already taken (a fresh reversal turns to starboard) [rad]; below pi", hi=3.0, lo=0.0),
    *_refmodel_specs("depth", 0.5, 0.5, 0.2, "m/s", "m/s^2"),
    *_refmodel_specs("speed", 0.5, 0.2, 0.2, "m/s^2", "m/s^3"),
    Spec("speed_profile", "route", "route: slow down before sharp turns, vertical legs and the last waypoint "
         "(core/speed_profile.py); cruise: the cruise speed on every leg (the paper)", choices=("route", "cruise")),
    _pos("speed_profile.decel", 0.1, "route profile: braking deceleration towards a waypoint [m/s^2]; 0.001-10",
         lo=1e-3, hi=10.0),
    _pos("speed_profile.min_speed", 0.2, "route profile: the slowest speed set before a waypoint is entered, and "
         "the fastest position-hold speed on a vertical leg [m/s]; 0.01-5", lo=0.01, hi=5.0),
    _pos("speed_profile.turn_rate", 0.2, "route profile: yaw rate the turn speed is computed for [rad/s]; 0.01-5",
         lo=0.01, hi=5.0),
    _pos("speed_profile.excursion", 2.0, "route profile: largest excursion from the next leg after a turn at a "
         "waypoint [m]; 0.01-1000", lo=0.01, hi=1e3),
    _pos("speed_profile.hold_gain", 0.2, "position hold on a vertical leg: speed per metre of along-course offset "
         "[1/s]; 0.01-10", lo=0.01, hi=10.0),
    _pos("speed_profile.climb_rate", 0.4, "route profile: a sloped leg is flown no faster than its depth change "
         "can follow at this climb or dive rate [m/s]; 0.01-10", lo=0.01, hi=10.0),
    _pos("outlier.max_speed", 5.0, "odometry that moves further than outlier.max_speed * dt + outlier.margin from "
         "the last plausible sample is an outlier: counted, and the route never advances on it [m/s]; 0.1-100",
         lo=0.1, hi=100.0),
    _nonneg("outlier.margin", 2.0, "see outlier.max_speed [m]", hi=1e4),
    _pos("circling_angle", 2.0 * math.pi, "net heading change on one leg that is reported as circling (a leg needs "
         "at most pi) [rad]; 3.2-100", lo=3.2, hi=100.0),
    MAX_STAMP_JUMP,
    Spec("world_frame", "world", "frame_id of the path and the reference (ENU)"),
    Spec("body_frame", "base_link", "child_frame_id of the reference twist (FLU)"),
    FRAME_CONVENTION,
    INPUT_QOS,
)


def _dof_specs(dof, lam, k, phi, theta, tau_max, d_max, lam_used=True):
    unit = "N" if dof in ("surge", "heave") else "N m"
    specs = []
    if lam_used:
        specs.append(_pos(f"{dof}.lam", lam, f"{dof}: sliding surface slope lambda [1/s] (eq. 9)", read_only=False))
    specs += [
        _pos(f"{dof}.k", k, f"{dof}: switching gain k [{unit}] (eq. 12-14)", read_only=False),
        _pos(f"{dof}.phi", phi, f"{dof}: boundary layer thickness phi (eq. 14)", read_only=False),
        _pos(f"{dof}.theta", theta, f"{dof}: fuzzy adaptation gain theta (eq. 18)", read_only=False),
        _pos(f"{dof}.tau_max", tau_max, f"{dof}: actuator limit [{unit}]", read_only=False),
        _pos(f"{dof}.d_max", d_max, f"{dof}: the disturbance bound the gains are designed for [{unit}]; the fuzzy "
             "weights are projected onto |B_r| <= d_max, so |d_hat| <= d_max; 0.001-1e5", read_only=False, lo=1e-3,
             hi=1e5),
    ]
    return specs


CONTROLLER = (
    Spec("mode", "fsmc", "control law: the PID baseline (not in the paper: docs/control.md), SMC with sgn (eq. 12), "
         "SMC with tanh (eq. 14), or FSMC (eq. 14-18)", choices=MODES, read_only=False),
    *_dof_specs("surge", 1.0, 50.0, 0.1, 1200.0, 300.0, 120.0, lam_used=False),
    *_dof_specs("heave", 0.5, 30.0, 0.055, 710.0, 500.0, 30.0),
    *_dof_specs("yaw", 0.5, 25.0, 0.3, 200.0, 100.0, 60.0),
    Spec("attitude_control", True, "also stabilise roll and pitch (on a vehicle that rolls or pitches, with a 6-DOF "
         "section in its vehicle file; the paper model is level and gets exactly zero K and M)"),
    *_dof_specs("roll", 1.0, 10.0, 0.465, 29.9, 100.0, 20.0),
    Spec("roll.setpoint", 0.0, "roll set-point phi_d [rad]", lo=-0.5, hi=0.5, read_only=False),
    *_dof_specs("pitch", 1.0, 60.0, 1.29, 64.8, 100.0, 100.0),
    Spec("pitch.setpoint", 0.0, "pitch set-point theta_d [rad]", lo=-0.5, hi=0.5, read_only=False),
    Spec("depth_control", "heave", "heave: depth by a force along z (the paper); pitch: depth through pitch for a "
         "vehicle with stern planes and no heave actuator (a vertical line of sight sets theta_d, the pitch gains "
         "track it; roll is not controlled: docs/control.md, 'Depth through pitch')", choices=("heave", "pitch")),
    _pos("depth.lookahead", 5.0, "depth_control pitch: look-ahead Delta_z of the vertical line of sight "
         "theta_d = atan(z~ / Delta_z) [m]; 0.5-1000", lo=0.5, hi=1e3, read_only=False),
    _pos("pitch.max", 0.35, "depth_control pitch: largest pitch reference |theta_d| [rad]; 0.01-1.2", lo=0.01,
         hi=1.2, read_only=False),
    Spec("moment_limits", "fixed", "fixed: pitch.tau_max and yaw.tau_max as given; fins: at most what the vehicle "
         "file's fins make at the measured speed, sum L |x_fin| angle_max u^2 (fin authority falls with u^2, so the "
         "law's saturation and anti-windup see it)", choices=("fixed", "fins")),
    Spec("water.observer", False, "estimate the water-relative velocity and the current from the odometry's "
         "ground velocity and the commanded wrench (core/current_observer.py): c_hat's Coriolis and Munk terms, "
         "the drag feed-forward and the fins' limits then act on nu_r, not on the velocity over ground"),
    _pos("water.gain", 0.1, "water.observer: the current estimate's gain L_c [1/s]; 0.001-10", lo=1e-3,
         hi=10.0),
    _pos("water.sway_floor", 0.2, "water.observer: the least sway damping rate k_v the observer's model "
         "assumes [1/s]; 0.001-10", lo=1e-3, hi=10.0),
    Spec("water.surge", "ground", "water.observer: the speed u_d that surge tracks is over ground (the route's "
         "braking curves and turn speeds are) or through the water (a torpedo AUV's speed loop: its fins' flow)",
         choices=("ground", "water")),
    _nonneg("water.min_speed", 0.0, "water.observer with water.surge ground: never slower than this through the "
            "water [m/s] (a fin vehicle's fins need flow); 0-10", hi=10.0),
    _nonneg("gain_speed", 0.0, "> 0: yaw.k and pitch.k are for this speed through the water [m/s] and scale with "
            "it, k max(u, 0.5) / gain_speed (a fin vehicle: its unstable Munk rates and its fins' authority grow "
            "with speed; docs/control.md); 0: k fixed; 0-10", hi=10.0),
    Spec("damping_feedforward", "measured", "measured: eq. 13's drag term X_hat |x'| x' on the measured rate (the "
         "paper); reference: on the reference's rate x_d', so the vehicle's own drag damps the tracking error "
         "(a vehicle with large quadratic drag, the REMUS: docs/control.md)", choices=("measured", "reference")),
    _pos("depth.min_speed", 0.5, "depth_control pitch: the speed below which the climb-rate feed-forward "
         "asin(z_d' / U) takes U = this [m/s]; 0.05-10", lo=0.05, hi=10.0),
    Spec("vehicle_file", "vehicles/paper.yaml", "vehicle file the model estimates m_hat, X_hat, c_hat come from"),
    _pos("estimate_scale.inertia", 1.0, "factor on the estimated inertias m_hat (model mismatch)", hi=100.0),
    _pos("estimate_scale.damping", 1.0, "factor on the estimated drags X_hat (model mismatch)", hi=100.0),
    _nonneg("estimate_scale.coriolis", 1.0, "factor on the estimated Coriolis coefficients c_hat (model mismatch)", hi=100.0),
    Spec("fuzzy.centres", list(PAPER_CENTRES), "centres of the five Gaussian sets on s (section V)", length=5),
    _pos("fuzzy.sigma", PAPER_SIGMA, "deviation of the Gaussian sets (section V: pi/12); 0.01-10 (narrower sets "
         "than 0.01 do not overlap: the basis is one-hot and eq. 18 learns nothing between centres)", lo=0.01,
         hi=10.0),
    _nonneg("fuzzy.leakage", 0.1, "e-modification gain sigma_e of the adaptation (core/fuzzy.py); 0-0.4 (0: "
            "eq. 18 with projection only; beyond 0.4 the ultimate bound of docs/control.md needs k > d_max)", hi=0.4),
    _pos("max_adapt_dt", 1.0, "longest interval integrated by one adaptation step [s]"),
    _pos("input_timeout", 1.0, "age of odometry (or of the reference for the latest odometry) after which "
         "the safe command is given [s], on the node's clock: sim time with use_sim_time (lock-step: machine load "
         "changes nothing), else the steady clock; at least 0.01 s, more than a message takes to arrive (a shorter one "
         "gives the safe action for every step and the mission never completes)", read_only=False, lo=0.01,
         hi=3600.0),
    Spec("safe_action", "zero", "with odometry but no usable reference: zero wrench, or hold the current depth "
         "and heading at zero speed (with no usable odometry it is always zero wrench)", choices=("zero", "hold"),
         read_only=False),
    MAX_STAMP_JUMP,
    _nonneg("extra_latency", 0.0, "emulate a slower computer: wait this long before each command [s]", hi=10.0),
    Spec("world_frame", "world", "expected frame_id of odometry (ENU)"),
    Spec("body_frame", "base_link", "frame_id of cmd_wrench and expected child_frame_id of odometry (FLU)"),
    FRAME_CONVENTION,
    INPUT_QOS,
)

ALLOCATOR = (
    Spec("vehicle_file", "vehicles/paper.yaml", "vehicle file whose `thrusters` are allocated to"),
    Spec("actuation", "thrusters", "thrusters: allocate to the thrusters; thrusters_and_fins: also to the fins, "
         "whose effectiveness L u|u| needs odometry (the body speed u of `odom`), and publish fin_cmd",
         choices=("thrusters", "thrusters_and_fins")),
    Spec("body_frame", "base_link", "frame_id of cmd_wrench, thruster_cmd and cmd_wrench_achieved (FLU)"),
    Spec("wrench_weight", [1.0] * 6, "when the thrusters cannot make the whole wrench: the weight of each FRD "
         "component's error X, Y, Z [1/N^2], K, M, N [1/(N m)^2] in the least squares (a larger one is given up "
         "last); 0.001-1000 each", length=6, lo=1e-3, hi=1e3),
    FRAME_CONVENTION,
    INPUT_QOS,
)

DEG = math.pi / 180.0


def _rate(sensor, default, desc):
    return Spec(f"{sensor}.rate", float(default), f"{desc} [Hz]; 0: no {sensor}; at most 1 / plant_sim.dt "
                "(the sensors sample the plant's steps)", lo=0.0, hi=1000.0)


# docs/navigation.md gives the data sheets; config/paper_nav.yaml a suite for a route with fixes
NAV_SENSORS = (
    Spec("enabled", False, "the vehicle's sensors and nav_filter in the loop: guidance and control get the filter's "
         "estimate, runs are judged on the true state (the core simulator; the nodes: docs/navigation.md)"),
    Spec("seed", 0, "seed of every sensor error", lo=0, hi=2**31 - 1),
    _pos("seabed_depth", 20.0, "depth of a flat seabed, NED [m] (the DVL's altitude is seabed_depth - z)", hi=1e4),
    _rate("imu", 10.0, "AHRS/IMU rate (sensor_msgs/Imu: orientation, rates, acceleration)"),
    Spec("imu.orientation_sigma", [0.1 * DEG, 0.1 * DEG, 0.2 * DEG], "AHRS roll, pitch, yaw white noise [rad]",
         length=3, lo=0.0, hi=1.0),
    Spec("imu.orientation_bias_sigma", [0.2 * DEG, 0.2 * DEG, 1.0 * DEG], "AHRS roll, pitch, yaw slow error "
         "(Gauss-Markov, stationary standard deviation) [rad]: Xsens MTi-300 0.2 deg roll/pitch, 1 deg yaw RMS",
         length=3, lo=0.0, hi=1.0),
    _pos("imu.orientation_bias_tau", 300.0, "correlation time of the slow orientation error [s] (1e9: constant)",
         hi=1e9),
    _nonneg("imu.gyro_noise_density", 0.01 * DEG, "gyro noise density [rad/s/sqrt(Hz)] (MTi-300: 0.01 deg/s/sqrt(Hz)); "
            "per reading, averaged over its period: density x sqrt(rate)", hi=1.0),
    _nonneg("imu.gyro_bias_sigma", 10.0 * DEG / 3600.0, "gyro bias [rad/s] (MTi-300 in-run bias stability 10 deg/h)",
            hi=1.0),
    _pos("imu.gyro_bias_tau", 600.0, "gyro bias correlation time [s]", hi=1e9),
    _nonneg("imu.accel_noise_density", 60e-6 * 9.80665, "accelerometer noise density [m/s^2/sqrt(Hz)] (MTi-300: "
            "60 ug/sqrt(Hz))", hi=10.0),
    _nonneg("imu.accel_bias_sigma", 15e-6 * 9.80665, "accelerometer bias, constant over a run [m/s^2] (MTi-300 "
            "in-run bias stability 15 ug)", hi=10.0),
    _rate("dvl", 5.0, "DVL bottom-track rate (geometry_msgs/TwistWithCovarianceStamped, body frame)"),
    _nonneg("dvl.sigma", 0.003, "DVL velocity white noise per axis [m/s] (Teledyne RDI Workhorse Navigator 1200 kHz "
            "single-ping precision at 1 m/s: 0.3 cm/s)", hi=1.0),
    _nonneg("dvl.bias_sigma", 0.001, "DVL velocity offset per axis, constant [m/s] (long-term accuracy +-0.1 cm/s)",
            hi=1.0),
    _nonneg("dvl.scale_sigma", 0.002, "DVL scale-factor error, constant per axis (long-term accuracy +-0.2 %)",
            hi=0.5),
    _nonneg("dvl.altitude_min", 0.5, "DVL minimum altitude for bottom lock [m] (Workhorse Navigator 1200: 0.5 m)",
            hi=1e4),
    _pos("dvl.altitude_max", 30.0, "DVL maximum altitude for bottom lock [m] (Workhorse Navigator 1200: 30 m)",
         hi=1e4),
    _pos("dvl.tilt_max", 20.0 * DEG, "DVL bottom lock lost beyond this roll or pitch [rad] (janus beams 30 deg "
         "from vertical; a modelling choice, not a data-sheet value)", hi=math.pi / 2),
    _rate("depth", 10.0, "pressure-depth rate (a pose with only z)"),
    _nonneg("depth.sigma", 0.01, "depth white noise [m] (Keller 33X: 0.01 % of a 10 bar full scale)", hi=10.0),
    _nonneg("depth.bias_sigma", 0.02, "depth offset, constant [m] (atmospheric pressure and density)", hi=10.0),
    _rate("gps", 1.0, "GPS fix rate, only at the surface (a pose with x, y)"),
    _nonneg("gps.sigma", 2.1, "GPS horizontal white noise per axis [m] (u-blox NEO-M8N: 2.5 m CEP = 2.1 m per axis)",
            hi=100.0),
    _nonneg("gps.max_depth", 0.2, "GPS fixes only while z <= this (the antenna out of the water) [m]", hi=10.0),
    _rate("usbl", 0.0, "USBL fix rate (a pose with x, y, z)"),
    _nonneg("usbl.range_fraction", 0.002, "USBL per-axis noise as a fraction of slant range (0.2 %; EvoLogics "
            "quotes < 0.1 % Drms for its S2C USBL, field results are worse)", hi=1.0),
    _nonneg("usbl.sigma_min", 0.05, "USBL per-axis noise floor [m]", hi=100.0),
    Spec("usbl.transceiver_ned", [0.0, 0.0, 0.0], "USBL transceiver position, NED [m]; within +-1e6 m", length=3,
         lo=-1e6, hi=1e6),
    Spec("world_frame", "world", "frame_id of pose_gt (read) and of the depth, GPS and USBL poses (written)"),
    Spec("body_frame", "base_link", "child_frame_id of pose_gt; frame_id of the IMU and DVL messages"),
    FRAME_CONVENTION,
    INPUT_QOS,
)



def _config(key, topic, msg, slots, desc):
    on = [n in slots for n in NAV_STATE]
    return (Spec(key, topic, f"{desc}: topic ({msg})"),
            Spec(f"{key}_config", on, f"{desc}: the state slots it updates (robot_localization's {key}_config: "
                 "x, y, z, roll, pitch, yaw, vx, vy, vz, vroll, vpitch, vyaw, ax, ay, az)", length=15, items="bool"),
            Spec(f"{key}_rejection_threshold", INF, f"{desc}: Mahalanobis gate [standard deviations]; a reading "
                 "beyond it is rejected and counted (robot_localization's name; inf: none)", lo=0.0, lo_open=True,
                 inf_ok=True))


# robot_localization's ekf_node names and defaults where they apply (its params/ekf.yaml)
NAV_FILTER = (
    *_config("imu0", "imu/data", "sensor_msgs/Imu", ("roll", "pitch", "yaw", "vroll", "vpitch", "vyaw"), "the AHRS"),
    *_config("twist0", "dvl/twist", "geometry_msgs/TwistWithCovarianceStamped", ("vx", "vy", "vz"), "the DVL"),
    *_config("pose0", "depth/pose", "geometry_msgs/PoseWithCovarianceStamped", ("z",), "the depth sensor"),
    *_config("pose1", "gps/pose", "geometry_msgs/PoseWithCovarianceStamped", ("x", "y"), "the GPS"),
    *_config("pose2", "usbl/pose", "geometry_msgs/PoseWithCovarianceStamped", ("x", "y", "z"), "the USBL"),
    Spec("process_noise_covariance", [0.05, 0.05, 0.06, 0.03, 0.03, 0.06, 0.025, 0.025, 0.04, 0.01, 0.01, 0.02,
                                      0.01, 0.01, 0.015],
         "Q's diagonal per second, state order as the configs (robot_localization's default); 0-1e6 each",
         length=15, lo=0.0, hi=1e6),
    Spec("initial_estimate_covariance", [1e-9] * 15, "P0's diagonal (robot_localization's default 1e-9: the filter "
         "trusts initial_state); 0-1e6 each", length=15, lo=0.0, hi=1e6),
    Spec("initial_state", [0.0] * 15, "the estimate at the start, state order as the configs (NED/FRD in the core); "
         "within +-1e6", length=15, lo=-1e6, hi=1e6),
    Spec("time_mode", "lockstep", "lockstep: publish odom for a step once nav_sensors/step and every reading it lists "
         "have come (the core simulator's order); realtime: fuse each reading as it comes, publish at frequency",
         choices=("lockstep", "realtime")),
    _pos("frequency", 10.0, "realtime: odom publishing rate [Hz] (robot_localization's frequency)", hi=1000.0),
    Spec("world_frame", "world", "frame_id of the poses read and of odom (robot_localization's world_frame)"),
    Spec("body_frame", "base_link", "frame_id of the IMU and DVL messages read, child_frame_id of odom"),
    FRAME_CONVENTION,
    INPUT_QOS,
)

SCHEMAS = {"plant_sim": PLANT, "los_guidance": GUIDANCE, "fsmc_controller": CONTROLLER,
           "thruster_allocator": ALLOCATOR, "nav_sensors": NAV_SENSORS, "nav_filter": NAV_FILTER}


def flatten(d, prefix=""):
    """Nested dict -> dotted keys, as ROS 2 reads nested params YAML."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


# Parameters every ROS 2 node has; a params file may set them for any node.
ROS_RESERVED = ("use_sim_time", "start_type_description_service")


def check_section(schema, values, node="node", where=None):
    """ConfigError for an unknown name in `values` (flat dict; with the closest known name) or a
    value its spec does not allow; `where` (a file) is named in the message."""
    specs = {s.name: s for s in schema}
    at = f" ({where})" if where else ""
    unknown = sorted(k for k in set(values) - set(specs)
                     if k not in ROS_RESERVED and not k.startswith("qos_overrides."))
    if unknown:
        raise ConfigError(f"{node}: unknown parameter {unknown[0]!r}{closest(unknown[0], specs)}{at}"
                          + (f" (and {unknown[1:]})" if unknown[1:] else "") + f"; known: {sorted(specs)}")
    for k, v in values.items():
        if k in specs:
            try:
                specs[k].check(v)
            except ConfigError as exc:
                raise ConfigError(f"{exc}{at}") from None
        elif k == "use_sim_time" and not isinstance(v, bool):
            raise ConfigError(f"parameter use_sim_time = {v!r} is not allowed: must be true or false{at}")


def validate(schema, values, node="node"):
    """Defaults overlaid with `values` (flat dict), each checked against its spec."""
    specs = {s.name: s for s in schema}
    check_section(schema, values, node)
    out = {}
    for name, spec in specs.items():
        out[name] = spec.check(values.get(name, spec.default))
    return out


@functools.lru_cache(maxsize=64)
def _parse_yaml(path, _mtime_ns):
    return read_yaml(path, "params file")


# the package's nodes above the core (their schemas live with them: recording/recorder_params.py);
# a params file may hold their sections, validated when the caller passes their schema in `extra`
OTHER_NODES = ("mcap_recorder",)
NODES = (*SCHEMAS, *OTHER_NODES)


def read_params_file(path, strict=True, extra=None):
    """A ROS 2 params file -> {node_name: {param: value}} (flat dotted names), for the nodes of
    this package. Accepts `node: {ros__parameters: {...}}` and the wildcard `/**` section, which
    applies to every node; node-specific values win. strict: a section that names no node of
    this package is refused (with the closest name), as are unknown and bad values (of the core's
    nodes, and of those whose schema is in extra: {node name: schema})."""
    sections = read_params_sections(path)
    common = sections.pop("**", {})
    if strict:
        for name, vals in sections.items():
            if name not in NODES:
                raise ConfigError(f"params file {path}: section {name!r} is no node of auv_fsmc{closest(name, NODES)}; "
                                  f"known: {list(NODES)}")
        for name, schema in {**SCHEMAS, **(extra or {})}.items():
            check_section(schema, {**common, **sections.get(name, {})}, name, f"params file {path}")
    return {name: {**common, **sections.get(name, {})} for name in set(sections) | set(SCHEMAS)}


def read_params_sections(path):
    """A ROS 2 params file -> {section name without its leading '/': {param: value}}, unmerged."""
    path = Path(path)
    try:
        doc = copy.deepcopy(_parse_yaml(path, path.stat().st_mtime_ns))
    except OSError as exc:
        raise ConfigError(f"params file {path}: cannot be read ({exc.strerror or exc})") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"params file {path}: malformed YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise ConfigError(f"params file {path}: top level must be a mapping of node names")
    sections = {}
    for node, body in doc.items():
        if not isinstance(body, dict) or not isinstance(body.get("ros__parameters", {}), dict):
            raise ConfigError(f"params file {path}: section {node!r} must hold a ros__parameters mapping")
        sections[str(node).lstrip("/")] = flatten(body.get("ros__parameters", {}))
    return sections


def markdown_tables(extra=None):
    """The README's parameter tables, generated from the schemas (and those in extra: {node: schema})."""
    out = []
    for node, schema in {**SCHEMAS, **(extra or {})}.items():
        out.append(f"#### `{node}`\n")
        out.append("| parameter | default | allowed | run-time | meaning |")
        out.append("|---|---|---|---|---|")
        for s in schema:
            d = s.default
            if isinstance(d, float):
                d = f"{d:.6g}"
            elif s.kind == "bool_array":
                d = ("true at " + ", ".join(n for n, on in zip(NAV_STATE, d) if on)) if any(d) else "none"
            elif isinstance(d, list) and len(d) > 6 and s.name == "waypoints":
                d = "the paper's route"
            elif isinstance(d, list) and len(d) > 6:
                d = f"[{d[0]:.4g}, ...] ({len(d)})"
            elif isinstance(d, list) and s.kind == "str_array":
                d = "[" + ", ".join(d) + "]"
            elif isinstance(d, list):
                d = "[" + ", ".join(f"{v:.4g}" for v in d) + "]"
            out.append(f"| `{s.name}` | `{d}` | {s.allowed()} | {'no' if s.read_only else 'yes'} | {s.description} |")
        out.append("")
    return "\n".join(out)
