# The bench config with the default scanner (1081 beams at 40 Hz), the view gain counted up
# to 45 deg above the horizontal
particle:
  view_gain_max_elevation_deg: 45
  simulation:
    cpu_threads: 1
coverage:
  samples_per_m2: 2
  voxel_size: 1
