# nbv::mission — the closed exploration loop, mission files, exports for real flights.
add_library(nbv_mission src/atomic_file.cpp src/geodetic.cpp src/flight_export.cpp
                        src/config.cpp src/mission_config.cpp)
add_library(nbv::mission ALIAS nbv_mission)
target_include_directories(nbv_mission PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_mission PUBLIC nbv::core nbv::mapping nbv::planning nbv::sim_world
                                  PRIVATE yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog
                                          nbv::geographiclib)
nbv_target_warnings(nbv_mission)
