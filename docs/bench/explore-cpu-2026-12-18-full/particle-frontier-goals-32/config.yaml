# The bench config with the default scanner (1081 beams at 40 Hz), 32 frontier goals a round
# (the nearest cubes of 16 m first)
particle:
  frontier_goals: 32
  simulation:
    cpu_threads: 1
coverage:
  samples_per_m2: 2
  voxel_size: 1
