# The paper's route on the 6-DOF vehicle (model fossen6dof, config/vehicles/paper.yaml) from rest
# in a 0.5 m/s current towards the north-east (45 degrees across the first legs), with the paper's
# disturbances and a 30 % mismatch in the law's estimates (1.3 x inertia and Coriolis, 0.7 x drag;
# test/test_simulator.py flies the other direction too).
#   mission_runner --params-file config/paper_6dof_current.yaml
#
# What differs from config/paper_disturbed.yaml, and why:
# - water.observer: the law's Coriolis and drag compensation act on the water-relative velocity
#   nu_r = nu - nu_c, estimated from the odometry and the law's own commands (core/current_observer.py).
#   On the velocity over ground, the Munk term c_r u v is wrong by c_r U V_c and the over-estimated
#   law misses waypoints (docs/control.md, "Currents").
# - ilos_sigma: integral LOS takes the steady crab angle the current asks.
# - reference.heading.rate_max / accel_max: the vehicle starts at rest and is swept at 0.5 m/s while
#   the first leg is 2 m long and 2 m deep. The crab it needs there is 45-70 degrees (asin(V_c,across /
#   U) at 0.5-0.7 m/s through the water). A reference limited to rate r and acceleration a turns
#   through d_psi in d_psi / r + r / a: for 1.2 rad that is 8 s with the defaults (0.2 rad/s,
#   0.1 rad/s^2), long enough to be set 1.3 m off waypoint 1; 4.3 s with 0.4 rad/s and 0.3 rad/s^2,
#   and the vehicle enters its sphere. The hull allows far more: 100 N m of yaw moment over
#   m_r = 10.84 kg m^2 is 9 rad/s^2, and the Munk moment c_r u v at 0.5 m/s both ways is 33 N m.
/**:
  ros__parameters:
    use_sim_time: true

plant_sim:
  ros__parameters:
    model: fossen6dof
    vehicle_file: vehicles/paper.yaml
    dt: 0.1
    time_mode: lockstep
    t_max: 400.0
    disturbance: paper         # d_u, d_w, d_r of section V
    current_ned: [0.35355339059327373, 0.35355339059327373, 0.0]    # 0.5 m/s towards 45 degrees
    initial_position_ned: [0.0, 0.0, 0.0]
    initial_euler: [0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]                # at rest over ground

los_guidance:
  ros__parameters:
    # (x, y, z) NED [m]: the paper's (x, z) waypoints (0,0) (2,2) (25,3) (47,1) (100,0) (40,2)
    waypoints: [0.0, 0.0, 0.0,  2.0, 0.0, 2.0,  25.0, 0.0, 3.0,  47.0, 0.0, 1.0,  100.0, 0.0, 0.0,  40.0, 0.0, 2.0]
    lookahead: 4.0
    acceptance_radius: 1.0
    cruise_speed: 1.0
    ilos_sigma: 0.2
    reference:
      heading: {rate_max: 0.4, accel_max: 0.3}

fsmc_controller:
  ros__parameters:
    mode: fsmc
    vehicle_file: vehicles/paper.yaml
    # the gains of config/paper.yaml (see there; docs/control.md, "Gains")
    surge: {k: 50.0, phi: 0.1, theta: 1200.0, tau_max: 300.0, d_max: 120.0}
    heave: {lam: 0.5, k: 30.0, phi: 0.055, theta: 710.0, tau_max: 500.0, d_max: 30.0}
    yaw:   {lam: 0.5, k: 25.0, phi: 0.3, theta: 200.0, tau_max: 100.0, d_max: 60.0}
    estimate_scale: {inertia: 1.3, damping: 0.7, coriolis: 1.3}
    water: {observer: true}
