particle:
  simulation:
    cpu_threads: 1
  gain_rate_drop_ratio: 0
  first_goal_by_gain_rate: false
coverage:
  samples_per_m2: 2
  voxel_size: 1
