# The indoor preset of the three indoor benchmark scenes (issue 32; docs/benchmarks.md "Indoor
# scenes"): fuel_maze (FUEL's Large Maze, 20 x 80 x 3 m, from the fuel branch), office (FALCON's,
# 15 x 30 x 2 m) and duplex (FALCON's two-storey office, 20 x 20 x 4 m), every planner:
#   JOBS=N scripts/explore-bench.sh OUT fuel_maze,office,duplex 1,2,3,4,5 particle,frontier,nbvp,fuel -- --config bench/explore_indoor.yaml
# The depth camera as the indoor planners fly it (FUEL's 80 x 60 deg to 4.5 m, forward,
# level), an indoor vehicle (0.2 m radius, 0.15 m margin) under FUEL's limits (2 m/s,
# 2 m/s^2, 0.9 rad/s yaw), a finer map, and the paper's density of particles per m^2 of
# floor. Every planner's distances are scaled from the outdoor defaults (a 30 m scanner, 64 m worlds) to the camera's 4.5 m and rooms of 4-7 m:
# view gains counted to the camera's range and within its field of view, goals searched and
# remembered over 1.5 m instead of 3-4 m, NBV views lifted within a storey.
mission:
  sensor: depth_camera
sensors:
  depth_camera:
    preset: indoor_80x60
vehicle:
  size_m: [0.2, 0.2, 0.2]
  safety_margin_m: 0.15
planning:
  flight:
    vmax_mps: 2.0
    amax_mps2: 2.0
    yaw_rate_radps: 0.9
mapping:
  resolution_m: 0.2
particle:
  visited_gap_radius_m: 1.5
  frontier_goal_spacing_m: 3
  frontier_goal_standoff_m: 1
  view_gain_range_m: 4.5
  view_gain_max_elevation_deg: 30
  simulation:
    cpu_threads: 1
    particle_count: 2048  # the paper's 16384 over 64 x 64 m: 4 per m^2 of floor, as here
    view_lift_m: 0.5
    view_lift_max_m: 1.0
    view_standoff_m: 1.0
    view_clearance_m: 0.5
    merge_radius_m: 2.5
frontier:
  # Indoors the nearest frontier cells lie behind a wall or a slab as often as not (near, but
  # far to fly): with 8 tried, the duplex's seed 1 ended at 38 % (no frontier reachable),
  # with 32 at 95 %.
  max_candidates: 32
  goal_radius_m: 1.5
  min_goal_distance_m: 1.0
nbvp:
  max_edge_m: 2.0
  gain_range_m: 4.5
coverage:
  samples_per_m2: 4
  voxel_size_m: 0.5
