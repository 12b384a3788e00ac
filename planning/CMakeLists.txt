# nbv::planning — OMPL paths checked against the map, NBV order for minimal flight time.
add_library(nbv_planning
  src/flight_limits.cpp src/planning_params.cpp src/path_planner.cpp src/trajectory.cpp
  src/tour_order.cpp src/cost_matrix.cpp src/route_planner.cpp src/route_validator.cpp
  src/route_json.cpp)
add_library(nbv::planning ALIAS nbv_planning)
target_include_directories(nbv_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_planning PUBLIC nbv::core nbv::mapping nbv::kinematics Eigen3::Eigen nlohmann_json::nlohmann_json
                                   PRIVATE nbv::ompl nbv::octomap nlohmann_json::nlohmann_json
                                           spdlog::spdlog nbv::parallel nbv::file_formats)
nbv_target_warnings(nbv_planning)
