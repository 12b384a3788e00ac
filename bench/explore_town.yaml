# The survey-scale world (town, 512 x 512 x 48 m) on the 2-core machine, four batteries:
#   build/bin/nbv explore --world town --planner PLANNER --seed 1 --config bench/explore_town.yaml --out OUT
# What differs from the defaults, and why:
# - four batteries of 15 minutes with a 5-minute swap at home between them: one battery sees a
#   few percent of the area;
# - the light scanner of bench/explore_light.yaml (271 beams at 20 Hz), so that an hour of
#   flight simulates in hours, not days, on two shared cores;
# - a 0.5 m map: the frontier grid over the box is then 1024 x 1024 x 96 cells (200 MB) where
#   0.25 m would be 8 times that, past mapping's max_grid_cells;
# - coverage with 2 samples per m^2 and 2 m voxels: at the defaults (10 per m^2, 0.5 m) the
#   ground truth would be 6.5 M samples and 100 M voxel centres (2.4 GB) asked of the map every
#   10 s (bench_sim_world BM_GroundTruth).
mission:
  batteries: 4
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
