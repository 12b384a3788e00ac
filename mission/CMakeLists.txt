# nbv::mission — the closed exploration loop in a simulated world: the vehicle's flight, the
# loop's rounds, the strategies (particle, frontier, nbvp), checkpoints and the run's outputs.
add_library(nbv_mission
  src/coverage_log.cpp
  src/mission_result.cpp
  src/flight.cpp
  src/return_home.cpp
  src/exploration_run.cpp
  src/exploration_mission.cpp
  src/checkpoint.cpp
  src/explore_outputs.cpp
  src/strategies.cpp
  src/particle_strategy.cpp
  src/frontier_strategy.cpp
  src/nbvp_strategy.cpp
  src/fuel_strategy.cpp
  src/fuel_viewpoints.cpp
  src/unknown_in_view.cpp
  src/world_loading.cpp
)
add_library(nbv::mission ALIAS nbv_mission)
target_include_directories(nbv_mission PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_mission PUBLIC nbv::config nbv::report nbv::core nbv::mapping nbv::planning nbv::sim_world
                                  PRIVATE nbv::kinematics nbv::file_formats nlohmann_json::nlohmann_json spdlog::spdlog)
nbv_target_warnings(nbv_mission)
