# nbv::core — the particle NBV generator. Depends on Eigen and (optionally) CUDA only.
# The public headers (include/nbv) are the generator, its parameters and viewpoints; the
# backends' internals (src/: grids, physics, colliders, gap ranking) are shared by the CPU and
# CUDA backends and by the module's own tests and benchmarks (nbv_core_internals).
add_library(nbv_core
  src/params.cpp
  src/geometry.cpp
  src/colliders.cpp
  src/gap_ranking.cpp
  src/generator_base.cpp
  src/generator.cpp
  src/tiling.cpp
  src/tiled_generator.cpp
  src/cpu_backend.cpp)
add_library(nbv::core ALIAS nbv_core)
target_include_directories(nbv_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(nbv_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE nbv::parallel)
nbv_target_warnings(nbv_core)

if(NBV_HAVE_CUDA)
  target_sources(nbv_core PRIVATE src/cuda/cuda_device.cu src/cuda/cuda_backend.cu)
  target_compile_definitions(nbv_core PUBLIC NBV_HAVE_CUDA=1)
  target_link_libraries(nbv_core PUBLIC CUDA::cudart_static)
  target_compile_options(nbv_core PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)
else()
  target_sources(nbv_core PRIVATE src/cuda_device_none.cpp)
endif()

# For nbv's own tests and benchmarks only: the backends' internal headers.
add_library(nbv_core_internals INTERFACE)
add_library(nbv::core_internals ALIAS nbv_core_internals)
target_include_directories(nbv_core_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(nbv_core_internals INTERFACE nbv_core)
