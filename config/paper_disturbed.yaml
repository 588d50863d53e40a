# The paper's uncertain case (figs. 8-16): the scenario of paper.yaml with the disturbances
# of section V on the plant and a 20 % mismatch in the controller's model estimates
# (0.8 x inertia and Coriolis, 1.2 x drag).
#   ros2 run auv_fsmc plant_sim --ros-args --params-file config/paper_disturbed.yaml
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
    disturbance: paper         # d_u, d_w, d_r of section V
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
    # the gains of config/paper.yaml (see there; docs/control.md, "Gains")
    surge: {k: 50.0, phi: 0.1, theta: 1200.0, tau_max: 300.0, d_max: 120.0}
    heave: {lam: 0.5, k: 30.0, phi: 0.055, theta: 710.0, tau_max: 500.0, d_max: 30.0}
    yaw:   {lam: 0.5, k: 25.0, phi: 0.3, theta: 200.0, tau_max: 100.0, d_max: 60.0}
    estimate_scale: {inertia: 0.8, damping: 1.2, coriolis: 0.8}
