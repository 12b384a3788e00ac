# bench/explore_full.yaml with the particle planner's ablation switch (issue 35; scripts/ablation.sh's
# preset nbvs-off), for device lists that take a config file: every other key as there.
# Issue 7's table with the paper's scanner on a machine of few cores:
#   JOBS=N scripts/explore-bench.sh OUT WORLDS SEEDS particle,frontier,nbvp -- --config bench/explore_full.yaml
# The default mission (the Hokuyo UTM-30LX of the paper: 1081 beams at 40 Hz) with
# bench/explore_light.yaml's coverage sampling and one simulation thread, so that its figures
# compare with that file's. The light scanner's 1 deg beams lie 0.35 m apart at 20 m, wider
# than coverage's 0.2 m tau, so it leaves distant walls striped; this one does not.
particle:
  nbv_goals: false
  simulation:
    cpu_threads: 1
coverage:
  samples_per_m2: 2
  voxel_size_m: 1
