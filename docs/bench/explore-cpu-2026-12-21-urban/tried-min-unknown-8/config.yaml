particle:
  simulation:
    cpu_threads: 1
  min_unknown_in_view: 8
coverage:
  samples_per_m2: 2
  voxel_size: 1
