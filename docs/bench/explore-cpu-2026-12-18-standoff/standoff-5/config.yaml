particle:
  frontier_goal_standoff_m: 5
  simulation:
    cpu_threads: 1
coverage:
  samples_per_m2: 2
  voxel_size: 1
