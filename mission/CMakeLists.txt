# nbv::mission — the closed exploration loop, mission files, exports for real flights.
add_library(nbv_mission
  src/atomic_file.cpp
  src/coverage_log.cpp
  src/geodetic.cpp
  src/flight_export.cpp
  src/config.cpp
  src/mission_config.cpp
  src/exploration_mission.cpp
  src/checkpoint.cpp
  src/explore_outputs.cpp
  src/strategies.cpp
  src/particle_strategy.cpp
  src/frontier_strategy.cpp
  src/nbvp_strategy.cpp
  src/unknown_in_view.cpp
  src/flight_planning.cpp
  src/world_loading.cpp
)
add_library(nbv::mission ALIAS nbv_mission)
target_include_directories(nbv_mission PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_mission PUBLIC nbv::core nbv::mapping nbv::planning nbv::sim_world
                                  PRIVATE yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog
                                          nbv::geographiclib)
nbv_target_warnings(nbv_mission)

# The report page (web/): three.js and the viewer bundled by web/build.mjs into a generated
# source, so the program carries the page and needs no file or network at run time.
# web/node_modules comes from `npm ci` in scripts/install-deps.sh.
find_program(NBV_NODE node)
set(NBV_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
if(NOT NBV_NODE OR NOT EXISTS ${NBV_WEB_DIR}/node_modules/three/package.json
   OR NOT EXISTS ${NBV_WEB_DIR}/node_modules/esbuild/package.json)
  message(FATAL_ERROR "The report page needs node and web/node_modules: run scripts/install-deps.sh")
endif()
file(GLOB NBV_WEB_SOURCES CONFIGURE_DEPENDS ${NBV_WEB_DIR}/src/*)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_page.cpp
  COMMAND ${NBV_NODE} ${NBV_WEB_DIR}/build.mjs --out ${CMAKE_CURRENT_BINARY_DIR}/report_page.cpp
  DEPENDS ${NBV_WEB_DIR}/build.mjs ${NBV_WEB_DIR}/package-lock.json ${NBV_WEB_SOURCES}
  COMMENT "Bundling the report page (three.js + web/src)" VERBATIM)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NBV_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
target_sources(nbv_mission PRIVATE src/report.cpp src/report_png.cpp src/live_view.cpp
                                   src/progress.cpp ${CMAKE_CURRENT_BINARY_DIR}/report_page.cpp)
target_include_directories(nbv_mission PRIVATE src)
target_link_libraries(nbv_mission PUBLIC nlohmann_json::nlohmann_json PRIVATE PkgConfig::NBV_HTTPLIB)
# Each chunk of the page is one long literal, longer than ISO's minimum limit.
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/report_page.cpp PROPERTIES
                            COMPILE_OPTIONS -Wno-overlength-strings)
