# Issue 7's table on a machine of few cores:
#   JOBS=N scripts/explore-bench.sh OUT WORLDS SEEDS particle,frontier,nbvp -- --config bench/explore_light.yaml
# The default mission with a lighter scanner (271 beams at 20 Hz instead of 1081 at 40 Hz) and
# coverage sampling, as in bench/explore_noise.yaml but without its faults; the same sensor,
# vehicle and map for every planner.
sensors:
  hokuyo2d:
    beams: 271
    rate_hz: 20
particle:
  simulation:
    cpu_threads: 1
coverage:
  samples_per_m2: 2
  voxel_size_m: 1
