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
