# bench/plan_survey.yaml with the colliders thinned to 0.12 m instead of 2r less the
# tunnelling margin (0.4 m): 10^7 colliders or more on the survey block, the GPU figure of
# issue 34 (CUDA backend; the CPU tables would not fit the 2-core machine):
#   build/bin/nbv plan --cloud block.pcd --origin 52,5,0 --backend cuda --config bench/plan_survey_dense.yaml --out OUT
mission:
  batteries: 4
  battery_swap_s: 300
particle:
  simulation:
    max_steps: 200
    max_time_ms: 0
    collider_min_distance_m: 0.12
