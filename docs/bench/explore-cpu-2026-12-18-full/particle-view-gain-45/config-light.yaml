# bench/explore_light.yaml, with the view gain counted up to 45 deg above the horizontal
sensors:
  hokuyo2d:
    beams: 271
    rate_hz: 20
particle:
  view_gain_max_elevation_deg: 45
  simulation:
    cpu_threads: 1
coverage:
  samples_per_m2: 2
  voxel_size: 1
