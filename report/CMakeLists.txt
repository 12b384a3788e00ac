# nbv::report — what a person sees of a run: the self-contained report page (report.html) and
# its PNG, the live view served while a run goes on, the terminal progress bar. It reads the
# other modules' results as JSON in the shapes of their files, so it depends on none of them.
add_library(nbv_report src/report.cpp src/report_png.cpp src/live_view.cpp src/progress.cpp)
add_library(nbv::report ALIAS nbv_report)
target_include_directories(nbv_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE src)
target_link_libraries(nbv_report PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                                 PRIVATE nbv::file_formats spdlog::spdlog)
nbv_target_warnings(nbv_report)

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
target_sources(nbv_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/report_page.cpp)
target_link_libraries(nbv_report PRIVATE PkgConfig::NBV_HTTPLIB)
# Each chunk of the page is one long literal, longer than ISO's minimum limit.
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/report_page.cpp PROPERTIES
                            COMPILE_OPTIONS -Wno-overlength-strings)
