# The scenarios of `make study` (paper_study, docs/results.md), in the order of the page.
# Each: a base params file of config/, overrides per node (validated like a params file: a
# typo is an error that names it), how it runs, and the size of its paired Monte Carlo.
#   runner: ros   the three ROS nodes in lock-step, recorded to MCAP (the paper's case)
#           core  the core simulator (the ROS run equals it to 1e-9: test_nodes_mission.py)
#           hold  station keeping: plant and controller holding `hold` without guidance
#   campaign: scenarios per mode drawn around this one (study/campaign.py); 0: none. Only the
#           paper model runs as a batch; the 6-DOF hull's campaign one run at a time (compiled with numba), the
#           REMUS's (thrusters and fins) one run at a time through the objects (about 0.4 s a mission).
# Every mode flies every scenario: pid, smc_sign, smc_tanh, fsmc.
seed: 1
scenarios:
  - name: paper_certain
    title: "The paper's certain case"
    text: >-
      The paper's route without disturbances and with the exact model (figs. 4-7), raw LOS at 1 m/s
      (eq. 5 to the end of every leg: no waypoint capture).
    params: paper.yaml
    runner: ros
    campaign: 0
    overrides:
      los_guidance: {reference_model: none, speed_profile: cruise, waypoint_capture: false}

  - name: paper_raw_los
    title: "The paper's case, with the paper's raw LOS"
    text: >-
      The paper's route, disturbances (d_u = 3 sin(0.1t − π/4) N, d_w = 10 sin(…) N, d_r = 0.2 sin(…) N·m)
      and 20 % estimate mismatch (0.8 × inertia and Coriolis, 1.2 × drag), with the paper's guidance: raw
      LOS at a constant 1 m/s, no reference model, eq. 5 to the end of every leg (no waypoint capture).
    params: paper_disturbed.yaml
    runner: ros
    campaign: 1000
    overrides:
      los_guidance: {reference_model: none, speed_profile: cruise, waypoint_capture: false}

  - name: paper_reference
    title: "The paper's case, with the reference model"
    text: >-
      The same, with the shipped guidance: the third-order reference model and the route speed
      profile (docs/model.md, "Guidance"), so the controllers are handed a reference the vehicle can follow.
    params: paper_disturbed.yaml
    runner: core
    campaign: 1000
    overrides: {}

  - name: lawnmower
    title: "A lawnmower survey with vertical legs"
    text: >-
      Three 50 m survey lines 10 m apart joined by 90° turns, at 2, 6 and 3 m depth, the depth changes
      made on two vertical legs (pure depth changes at one horizontal position), under the paper's
      disturbances and mismatch.
    params: paper_disturbed.yaml
    runner: core
    campaign: 200
    overrides:
      plant_sim: {t_max: 700.0}
      los_guidance:
        waypoints: [0.0, 0.0, 0.0,  10.0, 0.0, 2.0,  60.0, 0.0, 2.0,  60.0, 10.0, 2.0,  60.0, 10.0, 6.0,
                    10.0, 10.0, 6.0,  10.0, 20.0, 6.0,  10.0, 20.0, 3.0,  60.0, 20.0, 3.0]

  - name: cross_current_los
    title: "A 0.3 m/s cross current, plain LOS"
    text: >-
      The paper's case (reference model) in a steady 0.3 m/s current from the west (NED [0, 0.3, 0]),
      across the route's long legs, with LOS that only corrects the sideslip it measures.
    params: paper_disturbed.yaml
    runner: core
    campaign: 200
    overrides:
      plant_sim: {current_ned: [0.0, 0.3, 0.0]}

  - name: cross_current_ilos
    title: "A 0.3 m/s cross current, integral LOS"
    text: >-
      The same current with integral LOS (ilos_sigma = 0.5), which integrates the cross-track error
      and so removes the offset a current leaves.
    params: paper_disturbed.yaml
    runner: core
    campaign: 200
    overrides:
      plant_sim: {current_ned: [0.0, 0.3, 0.0]}
      los_guidance: {ilos_sigma: 0.5}

  - name: disturbance_x3
    title: "The paper's disturbances × 3"
    text: >-
      The paper's case (reference model) with every disturbance amplitude tripled: 9 N in surge, 30 N in
      heave (the heave gain k is 30 N), 0.6 N·m in yaw.
    params: paper_disturbed.yaml
    runner: core
    campaign: 200
    overrides:
      plant_sim: {disturbance_amplitude: [9.0, 0.0, 30.0, 0.0, 0.0, 0.6]}

  - name: mismatch_50
    title: "A 50 % model mismatch"
    text: >-
      The paper's case (reference model) with the controller's estimates off by 50 %: 0.5 × inertia
      and Coriolis, 1.5 × drag.
    params: paper_disturbed.yaml
    runner: core
    campaign: 200
    overrides:
      fsmc_controller:
        estimate_scale: {inertia: 0.5, damping: 1.5, coriolis: 0.5}

  - name: noisy_odometry
    title: "Noisy odometry, judged on the true state"
    text: >-
      The paper's case (reference model) with the odometry 0.1 m and 0.01 rad noisy (a USBL-aided
      navigation's order), the guidance and the controllers fed the noisy odometry; every verdict is taken
      on the true state that plant_sim publishes beside it (pose_gt), the odometry's verdict counted beside.
    params: paper_disturbed.yaml
    runner: core
    campaign: 200
    overrides:
      plant_sim: {noise_position: 0.1, noise_angle: 0.01}

  - name: dense_route
    title: "A dense, planner-style route"
    text: >-
      22 legs of about 4 m along a smooth curve (config/dense_route.yaml) under the paper's disturbances and
      mismatch: no leg lasts the 15 s settling window, so the per-DOF steady bounds judge nothing and the
      run is judged on its spheres and its distance from the path (tracking_path).
    params: dense_route.yaml
    runner: core
    campaign: 200
    overrides:
      plant_sim: {disturbance: paper}
      fsmc_controller:
        estimate_scale: {inertia: 0.8, damping: 1.2, coriolis: 0.8}

  - name: six_dof
    title: "The 6-DOF paper vehicle"
    text: >-
      The paper's case (reference model) on the coupled 6-DOF model of the same hull
      (model: fossen6dof), which rolls and pitches; roll and pitch held level by the attitude laws.
    params: paper_disturbed.yaml
    runner: core
    campaign: 200
    overrides:
      plant_sim: {model: fossen6dof}

  - name: remus_survey
    title: "The REMUS 100 on its fins"
    text: >-
      A fin-controlled torpedo AUV (Prestero 2001: one propeller, rudder, stern planes, no heave
      actuator) flying a survey with depth changes 3 → 6 → 4 → 8 m at 1.5 m/s from rest, depth through
      pitch (docs/control.md, "Depth through pitch"), through the thruster and fin allocation.
    params: remus_survey.yaml
    runner: core
    campaign: 0
    overrides: {}

  - name: remus_survey_disturbed
    title: "The REMUS 100 under disturbances and a current"
    text: >-
      The same survey under the paper's disturbances scaled to the REMUS's inertia (1.1 N, 2.9 N,
      0.15 N·m), 20 % estimate mismatch and a 0.2 m/s cross current with integral LOS, started in steady
      flight. The campaign draws around it as around the paper's case: the disturbances' amplitude and phase,
      a current added to the cross current, the estimate scales, the start, odometry noise.
    params: remus_survey_disturbed.yaml
    runner: core
    campaign: 200
    overrides: {}

  - name: remus_current_from_rest
    title: "The REMUS 100 from rest in a current, over its speed range"
    text: >-
      80 m survey lines 30 m apart with 7-8 m of depth change per line (3 → 10 → 3 → 11 m) at 2.0 m/s, from
      rest in a 0.3 m/s current diagonal to the lines, with the water-relative observer in the law
      (water.observer); 5 m spheres (Prestero's REMUS turns on 6-9 m circles).
    params: remus_survey.yaml
    runner: core
    campaign: 0
    overrides:
      los_guidance: {waypoints: [0.0, 0.0, 3.0, 80.0, 0.0, 10.0, 80.0, 30.0, 10.0, 0.0, 30.0, 3.0, 0.0, 60.0, 3.0,
                                 80.0, 60.0, 11.0], cruise_speed: 2.0, acceptance_radius: 5.0, ilos_sigma: 0.3}
      plant_sim: {current_ned: [-0.212, 0.212, 0.0], initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}

  - name: paper_nav
    title: "The paper's case on the vehicle's own navigation"
    text: >-
      The paper's case (reference model) flown on an AHRS, a DVL, a depth sensor, GPS at the surface and a
      USBL at the launch point, fused by nav_filter (robot_localization's EKF; config/paper_nav.yaml):
      guidance and control fly the estimate, every verdict on the true state. The campaign also draws the
      sensors' errors and the filter's initial estimate.
    params: paper_nav.yaml
    runner: core
    campaign: 40
    overrides: {}

  - name: remus_survey_nav
    title: "The REMUS 100 on its own navigation"
    text: >-
      The survey from the surface on what the vehicle measures (config/remus_survey_nav.yaml): an AHRS with
      a fibre-optic-gyro class heading (0.1° slow error), the DVL's bottom track, the depth sensor and GPS
      at the start, fused by nav_filter (robot_localization's EKF); guidance and control fly the estimate,
      every verdict is taken on the true state (docs/navigation.md).
    params: remus_survey_nav.yaml
    runner: core
    campaign: 0
    overrides: {}

  - name: remus_survey_nav_ahrs
    title: "The REMUS 100 on a magnetic AHRS"
    text: >-
      The same with the MTi-300-class AHRS of the defaults: 1° of slow heading error, so 230 m of dead
      reckoning drift about 1.5 m; the filter's position process noise sized for it (Q_xy = 0.03 m²/s).
    params: remus_survey_nav.yaml
    runner: core
    campaign: 0
    overrides:
      nav_sensors: {imu.orientation_bias_sigma: [0.0035, 0.0035, 0.0175]}
      nav_filter:
        process_noise_covariance: [0.03, 0.03, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-5, 1.0e-5, 1.0e-5,
                                   1.0e-3, 1.0e-3, 1.0e-3, 0.1, 0.1, 0.1]

  - name: station_keeping
    title: "Station keeping"
    text: >-
      No route: hold 2 m depth, heading 0.5 rad and zero speed for 300 s under the paper's
      disturbances and mismatch; figures after 100 s.
    params: paper_disturbed.yaml
    runner: hold
    campaign: 0
    hold: {psi_d: 0.5, z_d: 2.0, u_d: 0.0, duration: 300.0, t_transient: 100.0}
    overrides: {}
