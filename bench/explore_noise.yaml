# The safety figure of issue 10:
#   JOBS=N scripts/explore-bench.sh OUT WORLDS 1,2,3,4,5,6,7,8,9,10 particle -- --config bench/explore_noise.yaml
# The default mission with faults on: 30 % of the scanner's beams dropped, 5 cm range noise,
# 5 cm / 1 degree localisation noise. Lighter than the default sensor (271 beams at 20 Hz
# instead of 1081 at 40 Hz) and coverage sampling, so that 50 full 15-minute flights fit the
# machines we have; what is flown is unchanged.
sensors:
  hokuyo2d:
    beams: 271
    rate_hz: 20
    noise:
      range_sigma_m: 0.05
      dropout: 0.3
localisation:
  position_noise_m: 0.05
  yaw_noise_rad: 0.0174533
# The planner knows its localisation is this poor, and keeps its margins to match: a heading
# error of 1 degree moves what a beam clears by 1.7 cm per metre of range, so beams clear free
# space only within 10 m (3 sigma: 0.52 m there), and the vehicle keeps 0.5 m (not 0.3 m) from
# what it has mapped. Without these, 1 of 50 flights touched a structure the map had placed
# wrongly (docs/reliability.md).
mapping:
  free_range_m: 10
vehicle:
  safety_margin_m: 0.5
particle:
  simulation:
    cpu_threads: 1
coverage:
  samples_per_m2: 2
  voxel_size_m: 1
