include(GoogleTest)

# One GoogleTest program per module: nbv_add_test(NAME SOURCES... LIBS ...)
function(nbv_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  nbv_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${name} TIMEOUT 600)
endfunction()

nbv_add_test(test_nbv SOURCES nbv/test_grid.cpp nbv/test_cuda_device.cpp nbv/test_generator.cpp
             LIBS nbv::core)
if(NBV_HAVE_CUDA)
  target_sources(test_nbv PRIVATE nbv/grid_kernel_probe.cu)
  target_compile_definitions(test_nbv PRIVATE NBV_TEST_CUDA=1)
endif()
nbv_add_test(test_sim_world SOURCES
  sim_world/test_catalog.cpp
  sim_world/test_world.cpp
  sim_world/test_worlds.cpp
  sim_world/test_sensor.cpp
  sim_world/test_vehicle.cpp
  sim_world/test_coverage.cpp
  sim_world/test_io.cpp
  LIBS nbv::sim_world)
nbv_add_test(test_mapping SOURCES
  mapping/test_occupancy_map.cpp
  mapping/test_fused_cloud.cpp
  mapping/test_collision_model.cpp
  mapping/test_cloud_io.cpp
  mapping/test_frontiers.cpp
  LIBS nbv::mapping nbv::octomap)
nbv_add_test(test_planning SOURCES
  planning/test_flight_limits.cpp
  planning/test_path_planner.cpp
  planning/test_tour_order.cpp
  planning/test_trajectory.cpp
  planning/test_route_planner.cpp
  LIBS nbv::planning nbv::mapping nbv::ompl nlohmann_json::nlohmann_json)
nbv_add_test(test_mission SOURCES
  mission/test_atomic_file.cpp
  mission/test_coverage_log.cpp
  mission/test_geodetic.cpp
  mission/test_flight_export.cpp
  mission/test_config.cpp
  LIBS nbv::mission nlohmann_json::nlohmann_json)
nbv_add_test(test_report SOURCES report/test_report.cpp LIBS nbv::mission PkgConfig::NBV_HTTPLIB)
add_executable(make_report_fixture report/make_report_fixture.cpp)
target_link_libraries(make_report_fixture PRIVATE nbv::mission)
nbv_target_warnings(make_report_fixture)
set(NBV_REPORT_FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/report_page)
add_test(NAME report.page.fixture COMMAND make_report_fixture ${NBV_REPORT_FIXTURE_DIR})
set_tests_properties(report.page.fixture PROPERTIES FIXTURES_SETUP report_page)
add_test(NAME report.page.chromium
         COMMAND ${NBV_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/report/report_page.test.mjs ${NBV_REPORT_FIXTURE_DIR})
set_tests_properties(report.page.chromium PROPERTIES FIXTURES_REQUIRED report_page TIMEOUT 120)
add_test(NAME report.live.chromium
         COMMAND ${NBV_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/report/report_live.test.mjs $<TARGET_FILE:make_report_fixture>)
set_tests_properties(report.live.chromium PROPERTIES TIMEOUT 120)
