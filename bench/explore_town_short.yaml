# The town of bench/explore_town.yaml with two batteries instead of four (a 35-minute mission):
# the device list's town flights (every planner, seed 1, four at once on the 16-core host) end
# within some 8 minutes of wall time. Figures: summary.json's memory (map_bytes, map_leaves at
# the end) and rounds_trace (each round's mission time, map nodes and wall ms).
#   build/bin/nbv explore --world town --planner PLANNER --seed 1 --config bench/explore_town_short.yaml --out OUT
mission:
  batteries: 2
  battery_swap_s: 300
sensors:
  hokuyo2d:
    beams: 271
    rate_hz: 20
mapping:
  resolution_m: 0.5
coverage:
  samples_per_m2: 2
  voxel_size_m: 2
