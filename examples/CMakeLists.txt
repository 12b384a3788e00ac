# The `nbv` command-line program: one source file per subcommand.
add_executable(nbv
  nbv/main.cpp
  nbv/explore_command.cpp
  nbv/plan_command.cpp
  nbv/bench_command.cpp
  nbv/worlds_command.cpp)
target_compile_definitions(nbv PRIVATE NBV_VERSION="${PROJECT_VERSION}")
# `nbv bench` draws its synthetic clouds with the simulation's own generator (nbv::core_internals).
target_link_libraries(nbv PRIVATE nbv::core_internals nbv::file_formats nbv::sim_world nbv::mapping nbv::planning nbv::config nbv::report nbv::mission
                                  nbv::flight_plan
                                  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
nbv_target_warnings(nbv)
