# nbv plan tests: a small, fast particle simulation over tests/flight_plan/data/ground_one_hole.xyz
mission:
  flight_time_budget_s: 300
  reserve_s: 30
  min_gain_threshold: 3
  takeoff_altitude_m: 5
vehicle:
  size_m: [0.3, 0.3, 0.3]
  safety_margin_m: 0.2
export:
  min_altitude_m: 1.0
particle:
  backend: cpu
  simulation:
    particle_count: 400
    max_steps: 1500
    view_lift_m: 2.5
    view_lift_max_m: 4.5
    view_clearance_m: 0.5
    view_standoff_m: 0.5
    merge_radius_m: 1.0
    min_gain_events: 5
    check_interval: 50
