include(GoogleTest)

# One GoogleTest program per module: nbv_add_test(NAME SOURCES... LIBS ...)
# PROPERTIES: more test properties for every test of the program.
function(nbv_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  nbv_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${name} TIMEOUT 600 ${T_PROPERTIES})
endfunction()

nbv_add_test(test_nbv SOURCES nbv/test_grid.cpp nbv/test_cuda_device.cpp nbv/test_generator.cpp
             LIBS nbv::core_internals)
if(NBV_HAVE_CUDA)
  target_sources(test_nbv PRIVATE nbv/grid_kernel_probe.cu)
  target_compile_definitions(test_nbv PRIVATE NBV_TEST_CUDA=1)
endif()
nbv_add_test(test_file_formats SOURCES file_formats/test_atomic_file.cpp LIBS nbv::file_formats)
nbv_add_test(test_sim_world SOURCES
  sim_world/test_catalog.cpp
  sim_world/test_world.cpp
  sim_world/test_worlds.cpp
  sim_world/test_fuel_scenes.cpp
  sim_world/test_sensor.cpp
  sim_world/test_vehicle.cpp
  sim_world/test_coverage.cpp
  sim_world/test_observability.cpp
  sim_world/test_io.cpp
  LIBS nbv::sim_world)
nbv_add_test(test_mapping SOURCES
  mapping/test_occupancy_map.cpp
  mapping/test_fused_cloud.cpp
  mapping/test_collision_model.cpp
  mapping/test_cloud_io.cpp
  mapping/test_frontiers.cpp
  mapping/test_frontier_structure.cpp
  LIBS nbv::mapping nbv::octomap)
# LAZ decoding against an independent decoder: laz-perf (tests/file_formats/laz, a test-time
# tool that scripts/install-deps.sh installs) decodes the committed LAZ fixtures to LAS first.
set(NBV_LAZ_DIR ${CMAKE_CURRENT_SOURCE_DIR}/file_formats/laz)
set(NBV_LAZ_REFERENCE_DIR ${CMAKE_CURRENT_BINARY_DIR}/laz_reference)
add_test(NAME laz.reference.lazperf
         COMMAND ${NBV_NODE} ${NBV_LAZ_DIR}/lazperf.mjs decode-all ${NBV_LAZ_DIR}/data ${NBV_LAZ_REFERENCE_DIR})
set_tests_properties(laz.reference.lazperf PROPERTIES FIXTURES_SETUP laz_reference TIMEOUT 120)
nbv_add_test(test_laz SOURCES file_formats/test_laz.cpp LIBS nbv::file_formats nbv::mapping
             PROPERTIES FIXTURES_REQUIRED laz_reference)
target_compile_definitions(test_laz PRIVATE NBV_LAZ_DATA_DIR="${NBV_LAZ_DIR}/data"
                           NBV_LAZ_REFERENCE_DIR="${NBV_LAZ_REFERENCE_DIR}")
nbv_add_test(test_planning SOURCES
  planning/test_flight_limits.cpp
  planning/test_path_planner.cpp
  planning/test_tour_order.cpp
  planning/test_trajectory.cpp
  planning/test_route_planner.cpp
  LIBS nbv::planning nbv::mapping nbv::ompl nlohmann_json::nlohmann_json)
nbv_add_test(test_config SOURCES config/test_config.cpp LIBS nbv::config)
target_compile_definitions(test_config PRIVATE NBV_BENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bench")
nbv_add_test(test_flight_plan SOURCES
  flight_plan/test_geodetic.cpp
  flight_plan/test_flight_export.cpp
  flight_plan/test_flight_planning.cpp
  flight_plan/test_georeference.cpp
  LIBS nbv::flight_plan nbv::mapping nlohmann_json::nlohmann_json PROJ::proj nbv::geographiclib PkgConfig::LIBZIP
       LibXml2::LibXml2)
nbv_add_test(test_mission SOURCES
  mission/test_coverage_log.cpp
  mission/test_flight.cpp
  mission/test_exploration_run.cpp
  mission/test_planning_in_world.cpp
  mission/test_exploration_mission.cpp
  mission/test_nbvp_strategy.cpp
  mission/test_particle_strategy.cpp
  mission/test_fuel_strategy.cpp
  LIBS nbv::mission nlohmann_json::nlohmann_json)
target_compile_definitions(test_mission PRIVATE NBV_BENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bench")
nbv_add_test(test_crash_safety SOURCES mission/test_crash_safety.cpp
             LIBS nbv::mapping nlohmann_json::nlohmann_json)
target_compile_definitions(test_crash_safety PRIVATE NBV_EXECUTABLE="$<TARGET_FILE:nbv>"
                           NBV_LSAN_SUPPRESSIONS="${PROJECT_SOURCE_DIR}/fuzz/lsan.supp")
add_dependencies(test_crash_safety nbv)
nbv_add_test(test_report SOURCES report/test_report.cpp LIBS nbv::report PkgConfig::NBV_HTTPLIB)
add_executable(make_report_fixture report/make_report_fixture.cpp)
target_link_libraries(make_report_fixture PRIVATE nbv::report)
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

# `nbv plan` end to end on a committed cloud (a ground plane with one hole) and a small config.
# Errors: the message and a non-zero exit, both (the echoed exit code follows the log).
set(NBV_PLAN_DATA ${CMAKE_CURRENT_SOURCE_DIR}/flight_plan/data)
set(NBV_PLAN_OUT ${CMAKE_CURRENT_BINARY_DIR}/plan_cli)
set(NBV_PLAN_ARGS plan --cloud ${NBV_PLAN_DATA}/ground_one_hole.xyz --config ${NBV_PLAN_DATA}/plan_small.yaml
    --backend cpu)
add_test(NAME plan.cli.flight
         COMMAND nbv ${NBV_PLAN_ARGS} --bbox 0,0,0,6,6,6 --start 1,5,4 --origin 47.397742,8.545594,488
                 --out ${NBV_PLAN_OUT})
set_tests_properties(plan.cli.flight PROPERTIES FIXTURES_SETUP plan_cli TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "NBVs flown.*outputs in")
foreach(file mission.plan mission.waypoints mission.kml mission.geojson nbvs.json route.json plan_summary.json report.html)
  add_test(NAME plan.cli.output.${file} COMMAND ${CMAKE_COMMAND} -E cat ${NBV_PLAN_OUT}/${file})
  set_tests_properties(plan.cli.output.${file} PROPERTIES FIXTURES_REQUIRED plan_cli)
endforeach()
set_tests_properties(plan.cli.output.mission.plan PROPERTIES PASS_REGULAR_EXPRESSION "\"fileType\": \"Plan\"")
set_tests_properties(plan.cli.output.mission.waypoints PROPERTIES PASS_REGULAR_EXPRESSION "^QGC WPL 110")
set_tests_properties(plan.cli.output.nbvs.json PROPERTIES PASS_REGULAR_EXPRESSION "\"rank\": 1")
set_tests_properties(plan.cli.output.plan_summary.json PROPERTIES PASS_REGULAR_EXPRESSION "optimistic")
add_test(NAME plan.cli.no_origin
         COMMAND nbv ${NBV_PLAN_ARGS} --bbox 0,0,0,6,6,6 --start 1,5,4 --out ${NBV_PLAN_OUT}_bare)
set_tests_properties(plan.cli.no_origin PROPERTIES TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "no flight-controller missions")
# The same cloud as LAZ (written by LASzip: format 7, chunks of 100 points, four scanner channels).
add_test(NAME plan.cli.laz
         COMMAND nbv plan --cloud ${NBV_PLAN_DATA}/ground_one_hole.laz --config ${NBV_PLAN_DATA}/plan_small.yaml
                 --backend cpu --bbox 0,0,0,6,6,6 --start 1,5,4 --out ${NBV_PLAN_OUT}_laz)
set_tests_properties(plan.cli.laz PROPERTIES TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "loaded 416 points from [^ ]*ground_one_hole.laz \\(laz\\).*NBVs flown")
function(nbv_plan_error name config regex)
  add_test(NAME plan.cli.error.${name}
           COMMAND sh -c "\"$0\" \"$@\"; echo \"nbv exit code $?\"" $<TARGET_FILE:nbv> plan
                   --cloud ${NBV_PLAN_DATA}/ground_one_hole.xyz --config ${NBV_PLAN_DATA}/${config}
                   --backend cpu --out ${NBV_PLAN_OUT}_error ${ARGN})
  set_tests_properties(plan.cli.error.${name} PROPERTIES TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "${regex}.*nbv exit code [1-9]")
endfunction()
nbv_plan_error(no_point_in_box plan_small.yaml "none of its [0-9]+ points lies in the box" --bbox 20,20,0,30,30,10 --start 25,25,5)
nbv_plan_error(origin_out_of_range plan_small.yaml "geodetic origin: latitude 91 deg is outside" --bbox 0,0,0,6,6,6 --start 1,5,4 --origin 91,8,400)
nbv_plan_error(box_inverted plan_small.yaml "inverted or flat" --bbox 6,0,0,0,6,6)
nbv_plan_error(box_flat plan_small.yaml "inverted or flat" --bbox 0,0,1,6,6,1)
nbv_plan_error(start_outside_box plan_small.yaml "outside the box" --bbox 0,0,0,6,6,6 --start 9,3,4)
nbv_plan_error(start_in_obstacle plan_small.yaml "in an obstacle" --bbox 0,0,0,6,6,6 --start 3,3,1.1)
nbv_plan_error(bbox_malformed plan_small.yaml "--bbox.*is not a finite number" --bbox 0,0,0,6,6,x)
nbv_plan_error(start_malformed plan_small.yaml "--start.*expected 3" --bbox 0,0,0,6,6,6 --start 1,5)
nbv_plan_error(budget_too_short plan_short_budget.yaml "too short to reach any NBV"
               --bbox 0,0,0,6,6,6 --start 1,5,4)
nbv_plan_error(origin_malformed plan_small.yaml "geodetic origin \"47.3,abc,400\".*\"abc\" is not a number" --origin 47.3,abc,400)

# The bad-input corpus: the nbv program itself on bad files and values, one test per case.
nbv_add_test(test_bad_input SOURCES bad_input/test_bad_input.cpp LIBS nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(test_bad_input PRIVATE NBV_EXECUTABLE="$<TARGET_FILE:nbv>"
                           NBV_TEST_PLAN_DATA="${NBV_PLAN_DATA}" NBV_LAZ_DATA_DIR="${NBV_LAZ_DIR}/data"
                           NBV_LSAN_SUPPRESSIONS="${PROJECT_SOURCE_DIR}/fuzz/lsan.supp")
add_dependencies(test_bad_input nbv)

# docs/ stays small: current tables as compact rows, the history in git (tests/docs/docs_size.cmake).
add_test(NAME docs.size COMMAND ${CMAKE_COMMAND} -DDOCS=${PROJECT_SOURCE_DIR}/docs -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/docs_size.cmake)
