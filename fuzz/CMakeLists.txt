# Fuzzing the loaders: libFuzzer targets (NBV_FUZZ=ON, clang; see run-all.sh), and in every
# build a replay of the committed inputs (fuzz.replay.<target>): the seed corpus and the
# inputs that once found a bug, run through the same LLVMFuzzerTestOneInput by a plain main.
if(NBV_FUZZ)
  add_custom_target(nbv_fuzz_all)
endif()

# nbv_fuzz_target(NAME SOURCE EXTENSION LIBS...): fuzz_NAME and its replay test.
function(nbv_fuzz_target name source extension)
  set(libs ${ARGN} spdlog::spdlog nbv::pcl)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_${name})
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/fuzz_${name})
  if(NBV_FUZZ)
    add_executable(fuzz_${name} ${source})
    target_compile_definitions(fuzz_${name} PRIVATE NBV_FUZZ_EXTENSION="${extension}")
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
    # --as-needed: PCL's link interface names all of VTK and Qt; a gpu-bundle must stay small.
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer -Wl,--as-needed)
    nbv_target_warnings(fuzz_${name})
    add_dependencies(nbv_fuzz_all fuzz_${name})
  elseif(NBV_BUILD_TESTS)
    add_executable(fuzz_${name}_replay ${source} replay_main.cpp)
    target_compile_definitions(fuzz_${name}_replay PRIVATE NBV_FUZZ_EXTENSION="${extension}")
    target_link_libraries(fuzz_${name}_replay PRIVATE ${libs})
    nbv_target_warnings(fuzz_${name}_replay)
    add_test(NAME fuzz.replay.${name} COMMAND fuzz_${name}_replay ${corpus} ${regressions})
    set_tests_properties(fuzz.replay.${name} PROPERTIES TIMEOUT 300 LABELS fuzz_replay
                         ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  endif()
endfunction()

nbv_fuzz_target(pcd fuzz_cloud.cpp .pcd nbv::mapping)
nbv_fuzz_target(ply fuzz_cloud.cpp .ply nbv::mapping)
nbv_fuzz_target(xyz fuzz_cloud.cpp .xyz nbv::mapping)
nbv_fuzz_target(las fuzz_cloud.cpp .las nbv::mapping)
nbv_fuzz_target(laz fuzz_cloud.cpp .laz nbv::mapping)
nbv_fuzz_target(stl fuzz_world.cpp .stl nbv::sim_world)
nbv_fuzz_target(obj fuzz_world.cpp .obj nbv::sim_world)
nbv_fuzz_target(ply_mesh fuzz_world.cpp .ply nbv::sim_world)
nbv_fuzz_target(world_pcd fuzz_world.cpp .pcd nbv::sim_world)
nbv_fuzz_target(mission_yaml fuzz_mission_yaml.cpp .yaml nbv::config)
