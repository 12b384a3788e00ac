# `nbv plan` on the synthetic survey block (bench/make_survey_block.cpp, docs/benchmarks.md
# "flight_plan: survey scale") with a step budget instead of a wall-time one, so that the NBVs
# found do not depend on the machine's load or speed:
#   build/bin/nbv plan --cloud block.pcd --origin 52,5,0 --config bench/plan_survey.yaml --out OUT
# What differs from the defaults, and why:
# - 200 steps a tile and no wall-time budget: the tiling test finds 36 of 36 holes 1.5 m wide
#   or more at 200 steps a tile; on the loaded 2-core machine the default 800 ms gave 50-73;
# - four batteries with a 5-minute swap: the holes lie all over 512 x 512 m.
mission:
  batteries: 4
  battery_swap_s: 300
particle:
  simulation:
    max_steps: 200
    max_time_ms: 0
