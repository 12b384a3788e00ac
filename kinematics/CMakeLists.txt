# nbv::kinematics — speed profiles along a straight segment under a speed and acceleration
# limit: the motion model the planner times routes with and the simulated vehicle flies.
add_library(nbv_kinematics src/speed_profile.cpp)
add_library(nbv::kinematics ALIAS nbv_kinematics)
target_include_directories(nbv_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
nbv_target_warnings(nbv_kinematics)
