# Google Benchmark programs; their recorded figures live in docs/benchmarks.md.
add_executable(bench_grid bench_grid.cpp)
target_link_libraries(bench_grid PRIVATE nbv::core_internals benchmark::benchmark benchmark::benchmark_main)

add_executable(bench_mapping bench_mapping.cpp)
target_link_libraries(bench_mapping PRIVATE nbv::mapping nbv::octomap
                                            benchmark::benchmark benchmark::benchmark_main)

add_executable(bench_planning bench_planning.cpp)
target_link_libraries(bench_planning PRIVATE nbv::planning nbv::mapping nbv::ompl
                                             benchmark::benchmark benchmark::benchmark_main)

add_executable(bench_sim_world bench_sim_world.cpp)
target_link_libraries(bench_sim_world PRIVATE nbv::sim_world
                                              benchmark::benchmark benchmark::benchmark_main)

add_executable(bench_laz bench_laz.cpp)
target_link_libraries(bench_laz PRIVATE nbv::file_formats nbv::mapping spdlog::spdlog benchmark::benchmark)

# The synthetic survey block of issue 34 (1.03e8 points) for `nbv plan`'s survey-scale figures.
add_executable(make_survey_block make_survey_block.cpp)
target_link_libraries(make_survey_block PRIVATE CLI11::CLI11)
