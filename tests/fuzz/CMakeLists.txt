# libFuzzer targets (configure with clang: CXX=clang++ cmake -DULYSSE_FUZZ=ON).
# Run them for a bounded time with tests/fuzz/run_fuzzers.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ULYSSE_FUZZ needs clang (CXX=clang++), got ${CMAKE_CXX_COMPILER_ID}")
endif()
if(NOT ULYSSE_BUILD_SERVER)
  message(FATAL_ERROR "ULYSSE_FUZZ needs ULYSSE_BUILD_SERVER")
endif()
# FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION (libFuzzer's convention): the PNG
# fast path skips chunk CRCs, or nearly every mutation would stop there.
set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
               -DFUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
# The code under test carries the coverage instrumentation (and ASan/UBSan
# checks) too: the server and every compiled core part, since a frame goes
# through features, estimators and tracking.
foreach(lib ulysse_server ulysse_core_base ulysse_core_geometry ulysse_core_scene ulysse_core_io
            ulysse_core_features ulysse_core_estimators ulysse_core_viz ulysse_core_tracking)
  if(TARGET ${lib})
    get_target_property(type ${lib} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${lib} PRIVATE ${fuzz_flags})
    endif()
  endif()
endforeach()
foreach(name cao_parser image_decode frame)
  add_executable(fuzz_${name} ${name}_fuzz.cc)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} PRIVATE ulysse_server)
endforeach()
