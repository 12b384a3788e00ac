# nbv::config — the mission YAML: the binder between YAML and parameter structs
# (config_section.hpp) and the whole file's layout (mission_config.hpp), one section per
# module, with the parameter structs of the use cases above (the loop, its strategies, the
# exports). Below the closed loop (mission) and `nbv plan` (flight_plan), which both read it.
add_library(nbv_config src/config_section.cpp src/mission_config.cpp)
add_library(nbv::config ALIAS nbv_config)
target_include_directories(nbv_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_config PUBLIC nbv::core nbv::mapping nbv::planning nbv::sim_world Eigen3::Eigen
                                 PRIVATE nbv::file_formats yaml-cpp spdlog::spdlog)
nbv_target_warnings(nbv_config)
