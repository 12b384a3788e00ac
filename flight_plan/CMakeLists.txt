# nbv::flight_plan — `nbv plan`: the next flight planned from a recorded cloud, its
# flight-controller exports (QGroundControl, MAVLink waypoint list, KML, GeoJSON) and the
# geodesy that places them on the earth.
add_library(nbv_flight_plan src/geodetic.cpp src/georeference.cpp src/flight_export.cpp src/dji_mission.cpp src/flight_planning.cpp)
add_library(nbv::flight_plan ALIAS nbv_flight_plan)
target_include_directories(nbv_flight_plan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_flight_plan PUBLIC nbv::config nbv::core nbv::planning nlohmann_json::nlohmann_json
                                      PRIVATE nbv::mapping nbv::report nbv::file_formats nbv::geographiclib nbv::parallel PROJ::proj PkgConfig::LIBZIP
                                              spdlog::spdlog)
nbv_target_warnings(nbv_flight_plan)
