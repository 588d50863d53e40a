# A route that the paper's own does not exercise (the paper vehicle, FSMC, no disturbance):
# - the first leg lies behind the start: the vehicle starts at the origin, facing north, and the
#   leg from (-20, 0) to (-10, 0) runs north, so its end is 10 m behind the vehicle;
# - two vertical legs, pure depth changes at one horizontal position: (-10, 15, 2) -> (-10, 15, 6)
#   and (10, 15, 6) -> (10, 15, 3);
# - turns of 90 and 180 degrees.
#   mission_runner --params-file config/route_checks.yaml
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

los_guidance:
  ros__parameters:
    waypoints: [-20.0, 0.0, 2.0,  -10.0, 0.0, 2.0,  -10.0, 15.0, 2.0,  -10.0, 15.0, 6.0,  10.0, 15.0, 6.0,
                10.0, 15.0, 3.0,  -5.0, 15.0, 3.0]
    lookahead: 4.0
    acceptance_radius: 1.0
    cruise_speed: 1.0

fsmc_controller:
  ros__parameters:
    mode: fsmc
    vehicle_file: vehicles/paper.yaml
