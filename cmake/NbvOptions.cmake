# Build options shared by every module.

find_program(NBV_CCACHE ccache)
if(NBV_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${NBV_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${NBV_CCACHE})
  set(CMAKE_CUDA_COMPILER_LAUNCHER ${NBV_CCACHE})
endif()

option(NBV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(NBV_SANITIZE)
  add_compile_options($<$<COMPILE_LANGUAGE:C,CXX>:-fsanitize=address,undefined>
                      $<$<COMPILE_LANGUAGE:C,CXX>:-fno-sanitize-recover=undefined>
                      $<$<COMPILE_LANGUAGE:C,CXX>:-fno-omit-frame-pointer>)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our own targets only (third-party headers are included as SYSTEM).
function(nbv_target_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wno-unused-parameter>)
endfunction()

# libFuzzer targets (fuzz/): every target is instrumented for coverage and built with
# ASan + UBSan; only the fuzz executables link libFuzzer's main. Use a build folder of its own.
option(NBV_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(NBV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "NBV_FUZZ needs clang (e.g. CC=clang-14 CXX=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options($<$<COMPILE_LANGUAGE:C,CXX>:-fsanitize=fuzzer-no-link,address,undefined>
                      $<$<COMPILE_LANGUAGE:C,CXX>:-fno-sanitize-recover=undefined>
                      $<$<COMPILE_LANGUAGE:C,CXX>:-fno-omit-frame-pointer>)
  add_link_options(-fsanitize=address,undefined)
endif()
