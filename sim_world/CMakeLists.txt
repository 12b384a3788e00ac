# nbv::sim_world — synthetic worlds, ground truth, simulated sensors and vehicle.
add_library(nbv_sim_world
  src/catalog.cpp
  src/mesh.cpp
  src/world.cpp
  src/world_io.cpp
  src/world_settings.cpp
  src/start.cpp
  src/procedural.cpp
  src/indoor_scenes.cpp
  src/procedural_town.cpp
  src/fuel_scenes.cpp
  src/maze.cpp
  src/trajectory.cpp
  src/vehicle.cpp
  src/sensor.cpp
  src/coverage.cpp
  src/observability.cpp)
add_library(nbv::sim_world ALIAS nbv_sim_world)
target_include_directories(nbv_sim_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_sim_world PUBLIC Eigen3::Eigen nbv::kinematics PRIVATE nbv::file_formats embree assimp::assimp nbv::pcl Threads::Threads)
nbv_target_warnings(nbv_sim_world)
