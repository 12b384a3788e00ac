# FUEL's benchmark setup (Zhou et al., RA-L 2021, Sec. VII, Table II; their code's
# exploration.launch and algorithm.xml), for the scenes fuel_bridge and fuel_maze:
#   JOBS=2 scripts/explore-bench.sh OUT fuel_bridge,fuel_maze 1,2,3,4,5 fuel,frontier,nbvp -- --config bench/explore_fuel.yaml
# A forward depth camera of 80 x 60 deg whose depth is fused to 4.5 m, vmax 2 m/s, amax 2 m/s^2,
# yaw rate 0.9 rad/s, a 0.1 m map; the same sensor, vehicle and map for every planner.
mission:
  sensor: depth_camera
  # FUEL starts hovering about 1 m above the floor.
  takeoff_altitude_m: 1.0
  # Exploration runs until the planner finds nothing left to explore, as FUEL's time is
  # measured (to the end of exploration), not to a coverage target; T95 comes from the log.
  coverage_target: 1.0
  # The paper's slowest baseline took 1037 +- 152 s on the maze.
  flight_time_budget_s: 1800
planning:
  flight:
    vmax_mps: 2.0
    amax_mps2: 2.0
    yaw_rate_radps: 0.9
    # FUEL flies on through its viewpoints, replanning from its velocity: 1.10x faster here.
    fly_through: true
mapping:
  # FUEL: sdf_map/resolution 0.1, max_ray_length 4.5
  resolution_m: 0.1
  max_range_m: 4.5
  no_return_clear_range_m: 4.5
# FUEL inflates obstacles by 0.2 m around a point vehicle; ours is a 0.2 m sphere with a 0.1 m margin.
vehicle:
  shape: sphere
  size_m: [0.2, 0.2, 0.2]
  safety_margin_m: 0.1
sensors:
  depth_camera:
    # FUEL: 640 x 480 at fx = fy = 387.2 (79 x 64 deg), every second pixel used; the paper
    # states 80 x 60 deg. 80 x 60 pixels at 10 Hz here (1 deg each: 8 cm apart at 4.5 m, finer
    # than the map): on the shared 2-core machine 160 x 120 at 15 Hz cost 1.3 s of map
    # insertion per second of flight.
    hfov_deg: 80
    vfov_deg: 60
    width: 80
    height: 60
    min_range_m: 0.2
    max_range_m: 4.5
    rate_hz: 10
coverage:
  samples_per_m2: 4
  tau_m: 0.1
  voxel_size_m: 0.25
# The frontier baseline's distances are made for the outdoor 30 m scanner: with the default
# 4 m it gave up after 3.6 % of the maze (every frontier cell near one flown to) and 85 % of
# the bridge. Scaled to the camera, of 1.5/1.0, 2.0/1.5 and 3.0/2.5 m tried on both scenes
# (seed 1), 3.0/2.5 was best: bridge T95 299 s (489 and 338 for the others), maze 54 % at
# 690 s (37 % at 770 s with 1.5/1.0) (docs/benchmarks.md, mission).
frontier:
  goal_radius_m: 3.0
  min_goal_distance_m: 2.5
