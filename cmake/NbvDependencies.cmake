# Every third-party dependency, from Debian 12's packages (scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(octomap REQUIRED)
find_package(ompl REQUIRED)
find_package(fcl REQUIRED)
find_package(PCL REQUIRED COMPONENTS common io filters kdtree)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
# Debian ships GeographicLib's find module, not a config file.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
# PROJ (projected survey CRSs to WGS-84, proj-data's grids) and libzip (DJI's KMZ missions).
find_package(PROJ 9 CONFIG REQUIRED)
# libzip through pkg-config: Debian 12's CMake config names zipcmp & co., which libzip-dev lacks.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# libxml2: the tests read the DJI missions back as XML.
find_package(LibXml2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# OctoMap and OMPL export variables, not targets: wrap them once here.
add_library(nbv_octomap INTERFACE)
target_include_directories(nbv_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(nbv_octomap INTERFACE ${OCTOMAP_LIBRARIES})
add_library(nbv::octomap ALIAS nbv_octomap)

add_library(nbv_ompl INTERFACE)
target_include_directories(nbv_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(nbv_ompl INTERFACE ${OMPL_LIBRARIES})
add_library(nbv::ompl ALIAS nbv_ompl)

add_library(nbv_pcl INTERFACE)
target_include_directories(nbv_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_compile_definitions(nbv_pcl INTERFACE ${PCL_DEFINITIONS})
target_link_libraries(nbv_pcl INTERFACE ${PCL_LIBRARIES})
add_library(nbv::pcl ALIAS nbv_pcl)

add_library(nbv_geographiclib INTERFACE)
target_include_directories(nbv_geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(nbv_geographiclib INTERFACE ${GeographicLib_LIBRARIES})
add_library(nbv::geographiclib ALIAS nbv_geographiclib)
