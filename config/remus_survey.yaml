# The REMUS 100 (config/vehicles/remus100.yaml, Prestero 2001) flying a survey with depth changes at its
# cruise speed, on its real actuators: one propeller, the rudder and the stern planes
# (actuation: thrusters_and_fins, thruster_allocator in between), depth through pitch (the vehicle has
# no heave actuator). Gains by the rules of docs/control.md ("Gains", "Depth through pitch").
#   mission_runner --params-file config/remus_survey.yaml
# The disturbed case: config/remus_survey_disturbed.yaml.
/**:
  ros__parameters:
    use_sim_time: true

plant_sim:
  ros__parameters:
    model: fossen6dof
    vehicle_file: vehicles/remus100.yaml
    actuation: thrusters_and_fins
    dt: 0.1
    time_mode: lockstep
    t_max: 900.0
    disturbance: none
    initial_position_ned: [0.0, 0.0, 3.0]
    initial_euler: [0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

los_guidance:
  ros__parameters:
    # (x, y, z) NED [m]: two 60 m survey lines 25 m apart, dive to 6 m, climb to 4 m, dive to 8 m
    waypoints: [0.0, 0.0, 3.0,  60.0, 0.0, 6.0,  60.0, 25.0, 6.0,  0.0, 25.0, 4.0,  0.0, 50.0, 4.0,
                60.0, 50.0, 8.0]
    lookahead: 6.0             # about 4.5 vehicle lengths
    acceptance_radius: 3.0     # MSS's REMUS example uses 5 m
    cruise_speed: 1.5
    reference:
      heading: {rate_max: 0.15, accel_max: 0.1}
      depth: {rate_max: 0.25, accel_max: 0.1}
      speed: {rate_max: 0.1, accel_max: 0.1}
    speed_profile: {turn_rate: 0.15, min_speed: 1.0}   # fins need flow: never slower than 1 m/s on a turn

thruster_allocator:
  ros__parameters:
    vehicle_file: vehicles/remus100.yaml
    actuation: thrusters_and_fins
    # X, M, N are what the propeller, stern planes and rudder are for; Y, Z and K come with them
    wrench_weight: [1.0, 0.001, 0.001, 0.001, 1.0, 1.0]

fsmc_controller:
  ros__parameters:
    mode: fsmc
    # Gains (docs/control.md, "Depth through pitch"): k above the disturbance plus the unmodelled terms (surge:
    # the turning term m_v |v r| ~ 4 N; pitch and yaw: the Munk and lift moments within the fins' 3.3 N m),
    # theta for an adaptation frequency of 1 rad/s (theta S / m = 1), phi for damping 0.85, k dt / (m phi) < 2.
    # surge.tau_max 8 N: above 8.3 N the propeller's torque (-0.1407 N m/N) alone rolls the vehicle past 0.2 rad.
    estimate_scale: {coriolis: 0.0}
    vehicle_file: vehicles/remus100.yaml
    depth_control: pitch
    # The law's c_hat terms take the velocity over ground; in a current the yaw Munk term c_r u v is then
    # wrong by up to 35 * 1.5 * 0.2 = 10 N m, three times what the rudder can make (3.3 N m at 1.5 m/s), and
    # turns the vehicle away: REMUS flies with c_hat = 0 (the fuzzy estimate and k cover those terms).
    moment_limits: fins        # pitch and yaw at most what the fins make at the measured speed
    depth: {lookahead: 5.0, min_speed: 0.5}
    surge: {k: 6.0, phi: 0.112, theta: 49.5, tau_max: 8.0, d_max: 6.0}
    yaw:   {lam: 0.5, k: 1.5, phi: 0.106, theta: 13.1, tau_max: 3.3, d_max: 3.0}
    pitch: {lam: 1.0, k: 1.5, phi: 0.106, theta: 13.1, tau_max: 3.3, d_max: 3.0, max: 0.35}
