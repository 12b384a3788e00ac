# nbv::file_formats — layout checks of .pcd/.ply files before PCL or Assimp reads them, the
# atomic file writer every module writes its outputs with, and the LAZ (LASzip) point
# decompressor (shared by mapping and sim_world; depends on the standard library only).
add_library(nbv_file_formats
  src/layout_check.cpp
  src/atomic_file.cpp
  src/laz_codec.cpp
  src/laz_items_pointwise.cpp
  src/laz_items_layered.cpp
  src/laz_reader.cpp
)
add_library(nbv::file_formats ALIAS nbv_file_formats)
target_include_directories(nbv_file_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
nbv_target_warnings(nbv_file_formats)
