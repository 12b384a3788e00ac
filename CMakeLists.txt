cmake_minimum_required(VERSION 3.22)
# C is enabled on purpose: Debian 12's PCL config pulls VTK, whose targets need MPI's C target.
project(nbv_planner VERSION 0.1.0
        DESCRIPTION "Particle next-best-view exploration planner for UAV mapping"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(NbvOptions)   # ccache, warnings, sanitizers
include(NbvCuda)      # NBV_CUDA=AUTO|ON|OFF -> NBV_HAVE_CUDA
include(NbvDependencies)

add_subdirectory(parallel)
add_subdirectory(nbv)
add_subdirectory(file_formats)
add_subdirectory(kinematics)
add_subdirectory(sim_world)
add_subdirectory(mapping)
add_subdirectory(planning)
add_subdirectory(config)
add_subdirectory(report)
add_subdirectory(mission)
add_subdirectory(flight_plan)
add_subdirectory(examples)

option(NBV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(NBV_BUILD_BENCH "Build the Google Benchmark programs" ON)
if(NBV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NBV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)  # fuzz.replay.* tests, and the libFuzzer targets with NBV_FUZZ=ON
