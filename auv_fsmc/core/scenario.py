"""Build the core objects of a scenario from validated node parameters.

The ROS nodes and the core simulator both come through here, so a params file means
the same thing to both.
"""
import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from . import params as P
from .errors import ConfigError
from .fins import effectiveness
from .control import ATTITUDE_DOFS, DOFS, ControllerConfig, DofGains, DofModel, SlidingModeController
from .disturbances import NO_DISTURBANCE, Current, OdometryNoise, SinusoidDisturbance
from .guidance import LOSGuidance
from .models import make_model
from .nav_filter import Navigator, make_ekf
from .sensors import make_sensor_suite
from .paths import default_params_file, resolve_config
from .plant import Plant
from .refmodel import DofLimits, ReferenceModelConfig
from .speed_profile import SpeedProfile
from .thrusters import Allocator
from .vehicle import load_vehicle


def check_together(vals):
    """The checks that need two nodes' parameters ({node: validated parameters}): each is a
    ConfigError naming both parameters, where alone each value is allowed."""
    pl, al = vals["plant_sim"], vals["thruster_allocator"]
    if pl["actuation"] != "wrench":
        a, b = resolve_config(pl["vehicle_file"]).resolve(), resolve_config(al["vehicle_file"]).resolve()
        if not load_vehicle(a).thrusters:     # the first thing wrong: the plant has nothing to allocate to
            raise ConfigError(f"plant_sim.actuation = {pl['actuation']!r} is not allowed with vehicle file "
                              f"{pl['vehicle_file']}: it has no thrusters section")
        if a != b:
            raise ConfigError(f"plant_sim.vehicle_file = {pl['vehicle_file']!r} and thruster_allocator.vehicle_file = "
                              f"{al['vehicle_file']!r} must name the same vehicle: the allocator commands the "
                              "plant's thrusters and fins by name")
    dt = pl["dt"]
    sens = vals.get("nav_sensors")
    if sens and sens["enabled"]:
        if pl["odometry_output"] != "truth_only":
            raise ConfigError(f"nav_sensors.enabled = true is not allowed with plant_sim.odometry_output = "
                              f"{pl['odometry_output']!r}: it must be 'truth_only' (the filter publishes odom)")
        for name in ("imu", "dvl", "depth", "gps", "usbl"):
            if sens[f"{name}.rate"] * dt > 1.0 + 1e-9:
                raise ConfigError(f"nav_sensors.{name}.rate = {sens[f'{name}.rate']:g} is not allowed with "
                                  f"plant_sim.dt = {dt:g}: at most 1 / dt = {1.0 / dt:g} Hz (the sensors sample "
                                  "the plant's steps)")
    for node in ("los_guidance", "fsmc_controller"):
        jump = vals[node]["max_stamp_jump"]
        if jump < 2.0 * dt:
            raise ConfigError(f"{node}.max_stamp_jump = {jump:g} is not allowed with plant_sim.dt = {dt:g}: it must be "
                              "at least 2 dt, or every odometry step is rejected as a jump")


def make_plant(p):
    """Plant from validated plant_sim parameters."""
    vehicle = load_vehicle(resolve_config(p["vehicle_file"]))
    model = make_model(p["model"], vehicle)
    rng = np.random.default_rng(p["seed"])
    current_rng, noise_rng = rng.spawn(2)
    disturbance = NO_DISTURBANCE
    if p["disturbance"] == "paper":
        disturbance = SinusoidDisturbance(tuple(p["disturbance_amplitude"]), p["disturbance_omega"],
                                          p["disturbance_phase"])
    current = Current(p["current_ned"], p["current_mu"], p["current_sigma"], current_rng)
    noise = OdometryNoise(p["noise_position"], p["noise_angle"], p["noise_velocity"], p["noise_rate"], noise_rng)
    eta = list(p["initial_position_ned"]) + list(p["initial_euler"])
    x0 = model.initial_state(eta, p["initial_velocity"])
    thrusters = fins = None
    if p["actuation"] != "wrench":
        if not vehicle.thrusters:
            raise ConfigError(f"plant_sim.actuation = {p['actuation']!r} is not allowed with vehicle file "
                              f"{p['vehicle_file']}: it has no thrusters section")
        thrusters = vehicle.thrusters
    if p["actuation"] == "thrusters_and_fins":
        if not vehicle.fins or p["model"] != "fossen6dof":
            raise ConfigError(f"plant_sim.actuation = 'thrusters_and_fins' needs model 'fossen6dof' and a vehicle "
                              f"file with fins; got model {p['model']!r}, {p['vehicle_file']} with "
                              f"{len(vehicle.fins)} fins")
        fins = vehicle.fins
    return Plant(model, p["dt"], x0, disturbance, current, noise, tau_max=vehicle.tau_max, thrusters=thrusters,
                 fins=fins)


def make_allocator(p):
    """The Allocator of validated thruster_allocator parameters."""
    vehicle = load_vehicle(resolve_config(p["vehicle_file"]))
    if not vehicle.thrusters:
        raise ConfigError(f"thruster_allocator.vehicle_file = {p['vehicle_file']!r}: the file has no thrusters section")
    fins = vehicle.fins if p["actuation"] == "thrusters_and_fins" else ()
    if p["actuation"] == "thrusters_and_fins" and not fins:
        raise ConfigError(f"thruster_allocator.actuation = 'thrusters_and_fins' is not allowed with vehicle file "
                          f"{p['vehicle_file']!r}: the file has no fins section")
    return Allocator(vehicle.thrusters, p["wrench_weight"], fins)


def reference_model_config(p):
    """The reference model of validated los_guidance parameters, or None (raw LOS)."""
    if p["reference_model"] == "none":
        return None
    lim = {d: DofLimits(*(p[f"reference.{d}.{f}"] for f in ("omega", "zeta", "rate_max", "accel_max")))
           for d in ("heading", "depth", "speed")}
    return ReferenceModelConfig(**lim, hysteresis=p["reference.heading.hysteresis"])


def speed_profile(p):
    if p["speed_profile"] == "cruise":
        return None
    return SpeedProfile(*(p[f"speed_profile.{f}"] for f in ("decel", "min_speed", "turn_rate", "excursion",
                                                             "hold_gain", "climb_rate")))


def make_guidance(p, n=None):
    """LOS guidance from validated los_guidance parameters (for a batch of n vehicles if n), flying from the
    leg that ends at `start_waypoint` (1: the whole route; a guidance restarted mid-route resumes there)."""
    g = LOSGuidance([p["waypoints"][i:i + 3] for i in range(0, len(p["waypoints"]), 3)],
                    p["lookahead"], p["acceptance_radius"], p["cruise_speed"],
                    p["ilos_sigma"], p["min_speed_sideslip"], n=n, reference=reference_model_config(p),
                    profile=speed_profile(p), max_speed=p["outlier.max_speed"],
                    outlier_margin=p["outlier.margin"], circling_angle=p["circling_angle"],
                    capture=p["waypoint_capture"], arrival_margin=p["arrival_margin"])
    start = p.get("start_waypoint", 1)
    if start > len(g.wps) - 1:
        raise ConfigError(f"los_guidance.start_waypoint = {start} is not allowed: the route has waypoints 1-"
                          f"{len(g.wps) - 1} after its start")
    if start > 1:
        g.k = start - 1 if n is None else np.full(n, start - 1)
    return g


def controller_config(p, vehicle=None):
    """ControllerConfig from validated fsmc_controller parameters."""
    if vehicle is None:
        vehicle = load_vehicle(resolve_config(p["vehicle_file"]))
    sd = vehicle.semi
    si, sx, sc = p["estimate_scale.inertia"], p["estimate_scale.damping"], p["estimate_scale.coriolis"]
    model = {
        "surge": DofModel(sd.m_u * si, sd.d_u * sx, sd.c_u * sc),
        "heave": DofModel(sd.m_w * si, sd.d_w * sx, 0.0),
        "yaw": DofModel(sd.m_r * si, sd.d_r * sx, sd.c_r * sc),
    }
    six = vehicle.six
    via_pitch = p["depth_control"] == "pitch"
    if via_pitch and six is None:
        raise ConfigError(f"fsmc_controller.depth_control = 'pitch' needs a vehicle file with a rigid_body section; "
                          f"{p['vehicle_file']} has none")
    attitude = p["attitude_control"] and six is not None and not via_pitch  # roll and pitch need the 6-DOF data
    if attitude or via_pitch:   # inertia with added mass, quadratic damping, from the vehicle's 6-DOF section
        for j, d in ((3, "roll"), (4, "pitch")):
            model[d] = DofModel((six.inertia[j - 3, j - 3] + six.M_A[j, j]) * si, six.D_quad[j] * sx, 0.0)
    if via_pitch:              # c_hat sin(theta): the restoring moment (z_g W - z_b B) sin(theta)
        model["pitch"] = DofModel(model["pitch"].m, model["pitch"].X, six.r_g[2] * six.W - six.r_b[2] * six.B)
    dofs = DOFS + ATTITUDE_DOFS if attitude else DOFS + ("pitch",) if via_pitch else DOFS
    fin_moment = None
    if p["moment_limits"] == "fins":
        if not vehicle.fins:
            raise ConfigError(f"fsmc_controller.moment_limits = 'fins' is not allowed with vehicle file "
                              f"{p['vehicle_file']}: it has no fins section")
        arms = [effectiveness(f, 1.0) * f.angle_max for f in vehicle.fins]      # per (m/s)^2, at the limit
        fin_moment = (float(sum(abs(a[4]) for a in arms)), float(sum(abs(a[5]) for a in arms)))
    observer = None
    if p["water.observer"]:
        est = dataclasses.replace(sd, m_u=sd.m_u * si, m_v=sd.m_v * si,   # Coriolis as the vehicle file has it
                                  d_u=sd.d_u * sx, d_v=sd.d_v * sx)
        lift = sum(abs(f.normal[1]) * f.lift_slope for f in (*vehicle.hull_lift, *vehicle.fins))
        surge = [t for t in vehicle.thrusters if abs(t.direction[0]) > 1e-9]
        thrust = (-math.inf, math.inf, 0.0)
        if surge:
            ends = [(t.f_min * t.direction[0], t.f_max * t.direction[0]) for t in surge]
            thrust = (sum(min(e) for e in ends), sum(max(e) for e in ends), max(t.time_constant for t in surge))
        observer = (est, p["water.gain"], p["water.sway_floor"], lift * sx, thrust)
    gains = {d: DofGains(lam=p.get(f"{d}.lam", 1.0), k=p[f"{d}.k"], phi=p[f"{d}.phi"],
                         theta=p[f"{d}.theta"], tau_max=p[f"{d}.tau_max"], d_max=p[f"{d}.d_max"]) for d in dofs}
    return ControllerConfig(mode=p["mode"], gains=gains, model=model, centres=tuple(p["fuzzy.centres"]),
                            sigma=p["fuzzy.sigma"], leakage=p["fuzzy.leakage"], max_adapt_dt=p["max_adapt_dt"],
                            attitude=attitude, attitude_setpoint=(p["roll.setpoint"], p["pitch.setpoint"]),
                            depth_control=p["depth_control"], depth_lookahead=p["depth.lookahead"],
                            pitch_max=p["pitch.max"], depth_min_speed=p["depth.min_speed"], fin_moment=fin_moment,
                            damping_feedforward=p["damping_feedforward"], observer=observer,
                            gain_speed=p["gain_speed"], min_water_speed=p["water.min_speed"],
                            surge_through_water=p["water.surge"] == "water")


def make_controller(p):
    return SlidingModeController(controller_config(p))


@dataclass
class Scenario:
    """Validated parameters of the three nodes."""
    plant: dict
    guidance: dict
    controller: dict
    allocator: dict = None
    sensors: dict = None          # nav_sensors
    nav_filter: dict = None

    @classmethod
    def from_params_file(cls, path=None, overrides=None):
        """Read a ROS 2 params file (default: the paper's) and validate each node's section.
        overrides: {node_name: {param: value}} applied on top."""
        sections = P.read_params_file(path or default_params_file())
        overrides = overrides or {}
        vals = {}
        for node, schema in P.SCHEMAS.items():
            merged = {**sections.get(node, {}), **overrides.get(node, {})}
            vals[node] = P.validate(schema, merged, node)
        return cls._checked(vals)

    @classmethod
    def _checked(cls, vals):
        """The Scenario of validated sections ({node: parameters}), once the checks of two nodes pass."""
        act, alloc = vals["plant_sim"]["actuation"], vals["thruster_allocator"]["actuation"]
        if act != "wrench" and act != alloc:
            raise ConfigError(f"plant_sim.actuation = {act!r} and thruster_allocator.actuation = {alloc!r} must "
                              "agree: the allocator commands the actuators the plant has")
        check_together(vals)
        return cls(*(vals[node] for node in P.SCHEMAS))

    def replaced(self, overrides):
        """This scenario with overrides ({node: {param: value}}) on top, as from_params_file would give it with
        them added: the sections they touch validated again (their validated values with the overrides), the
        others kept, the checks of two nodes run again. A campaign's draws (core: 8 ms a draw from the file)."""
        vals = dict(zip(P.SCHEMAS, (self.plant, self.guidance, self.controller, self.allocator, self.sensors,
                                    self.nav_filter)))
        for node, ov in overrides.items():
            if node not in P.SCHEMAS:
                raise ConfigError(f"overrides name node {node!r}: not one of {', '.join(P.SCHEMAS)}")
            vals[node] = P.validate(P.SCHEMAS[node], {**vals[node], **ov}, node)
        return self._checked(vals)

    @classmethod
    def defaults(cls):
        return cls(*(P.validate(P.SCHEMAS[n], {}, n) for n in P.SCHEMAS))

    def build(self):
        return make_plant(self.plant), make_guidance(self.guidance), make_controller(self.controller)

    @property
    def navigation(self):
        """True when the sensors and the navigation filter are in the loop (nav_sensors.enabled)."""
        return bool(self.sensors and self.sensors["enabled"])

    def navigator(self, plant):
        """The Navigator (sensors + filter) that gives guidance and control their odometry from
        `plant`'s true state, or None when nav_sensors.enabled is false."""
        if not self.navigation:
            return None
        return Navigator(plant, make_sensor_suite(self.sensors), make_ekf(self.nav_filter, plant.t))
