# nbv::parallel — the parallel loop every module shares. Header-only, standard library only.
add_library(nbv_parallel INTERFACE)
add_library(nbv::parallel ALIAS nbv_parallel)
target_include_directories(nbv_parallel INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nbv_parallel INTERFACE Threads::Threads)
