map:
  ascii: |
    ##########
    #........#
    #........#
    ##########
  resolution_m: 1.0
  origin_m: [10, 20]
  negate: false
zones:
  - {name: home, min_m: [11, 21], max_m: [14, 23]}
  - {name: goal, min_m: [16, 21], max_m: [19, 23]}
home_zone: home
goal_zone: goal
robots:
  count: 3
  start_zone: home
  footprint_m: 0.5
  max_speed_mps: 2.0
  max_turn_rate_radps: 3.0
  sensors: [position, compass, odometry, sonar, laser, regions, landmarks]
noise:
  position_variance_m2: 4
  compass_stddev_rad: 0.1
  drift_m_per_sqrt_m: 0.05
physics:
  tick_s: 0.1
  substeps: 5
  max_step_m: 0.2
  velocity_iterations: 4
  position_iterations: 2
  friction: 0.8
  free_kinematics: true
