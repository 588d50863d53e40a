# A planner-style route (the paper vehicle, FSMC, no disturbance): 22 legs of about 4 m, a smooth
# curve of +-4 m across and a descent to 1.9 m. No leg lasts the 15 s settling window, so the
# per-DOF steady figures have no samples here; the run is judged on its waypoints and on its
# distance from the path (core/failures.py, tracking_path).
#   mission_runner --params-file config/dense_route.yaml
/**:
  ros__parameters:
    use_sim_time: true

plant_sim:
  ros__parameters:
    model: paper
    vehicle_file: vehicles/paper.yaml
    dt: 0.1
    time_mode: lockstep
    t_max: 200.0

los_guidance:
  ros__parameters:
    # (x, y, z) NED [m]: y = 4 sin(x / 10), z = min(x / 20, 1.5) + 0.5 sin(x / 15), every 4 m of x
    waypoints: [0.000, 0.000, 0.000,  4.000, 1.558, 0.332,  8.000, 2.869, 0.654,  12.000, 3.728, 0.959,
                16.000, 3.998, 1.238,  20.000, 3.637, 1.486,  24.000, 2.702, 1.700,  28.000, 1.340, 1.878,
                32.000, -0.233, 1.923,  36.000, -1.770, 1.838,  40.000, -3.027, 1.729,  44.000, -3.806, 1.603,
                48.000, -3.985, 1.471,  52.000, -3.534, 1.340,  56.000, -2.525, 1.221,  60.000, -1.118, 1.122,
                64.000, 0.466, 1.049,  68.000, 1.976, 1.008,  72.000, 3.175, 1.002,  76.000, 3.872, 1.031,
                80.000, 3.957, 1.093,  84.000, 3.418, 1.184,  88.000, 2.340, 1.298]
    lookahead: 4.0
    acceptance_radius: 1.0
    cruise_speed: 1.0

fsmc_controller:
  ros__parameters:
    mode: fsmc
    vehicle_file: vehicles/paper.yaml
