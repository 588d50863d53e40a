# The paper's scenario (Sun et al., section V): Table 1 vehicle, RK4 at 0.1 s, the six
# (x, z) waypoints on y = 0, FSMC. A ROS 2 params file with one section per node:
#   ros2 run auv_fsmc plant_sim --ros-args --params-file config/paper.yaml
# The core simulator (`simulate`) and `mission_runner` read the same file.
/**:
  ros__parameters:
    use_sim_time: true

plant_sim:
  ros__parameters:
    model: paper
    vehicle_file: vehicles/paper.yaml
    dt: 0.1
    time_mode: lockstep
    t_max: 400.0
    disturbance: none          # the uncertain case: config/paper_disturbed.yaml
    initial_position_ned: [0.0, 0.0, 0.0]
    initial_euler: [0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

los_guidance:
  ros__parameters:
    # (x, y, z) NED [m]: the paper's (x, z) waypoints (0,0) (2,2) (25,3) (47,1) (100,0) (40,2)
    waypoints: [0.0, 0.0, 0.0,  2.0, 0.0, 2.0,  25.0, 0.0, 3.0,  47.0, 0.0, 1.0,  100.0, 0.0, 0.0,  40.0, 0.0, 2.0]
    lookahead: 4.0
    acceptance_radius: 1.0
    cruise_speed: 1.0

fsmc_controller:
  ros__parameters:
    mode: fsmc
    vehicle_file: vehicles/paper.yaml
    # k above the bound of disturbance plus 20 % model error; d_max (the fuzzy estimate is projected onto
    # it) also covers a 0.3 m/s current, whose drag and Munk terms the law, computing them from the
    # velocity over ground, gets wrong by up to ~70 N and ~40 N m; theta sets the adaptation's natural
    # frequency, phi its damping: every closed-loop pole
    # damped (zeta >= 0.7; heave phi 0.055 for zeta 0.85, phi 0.1 gave 0.47) and k dt / (m phi) < 2
    # (docs/control.md, "Gains"; the poles printed in docs/results.md)
    surge: {k: 50.0, phi: 0.1, theta: 1200.0, tau_max: 300.0, d_max: 120.0}
    heave: {lam: 0.5, k: 30.0, phi: 0.055, theta: 710.0, tau_max: 500.0, d_max: 30.0}
    yaw:   {lam: 0.5, k: 25.0, phi: 0.3, theta: 200.0, tau_max: 100.0, d_max: 60.0}
