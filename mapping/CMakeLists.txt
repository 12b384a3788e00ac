# nbv::mapping — OctoMap fused from scans, PCL clouds, the FCL collision model.
add_library(nbv_mapping
  src/occupancy_map.cpp
  src/octree_file.cpp
  src/file_util.cpp
  src/fused_cloud.cpp
  src/collision_model.cpp
  src/cloud_io.cpp
  src/text_cloud_io.cpp
  src/las_reader.cpp
  src/las_crs.cpp
  src/pcl_cloud_io.cpp
  src/frontiers.cpp
  src/frontier_structure.cpp
)
add_library(nbv::mapping ALIAS nbv_mapping)
target_include_directories(nbv_mapping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_mapping PUBLIC Eigen3::Eigen nbv::octomap
                                  PRIVATE nbv::file_formats nbv::parallel nbv::pcl ${FCL_LIBRARIES} fcl spdlog::spdlog)
nbv_target_warnings(nbv_mapping)
