# Each bench/*.cc is one benchmark executable (Google Benchmark or a plain report tool).
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# visp_compare.cc needs ViSP: built below, only when ViSP is installed.
list(REMOVE_ITEM benches ${CMAKE_CURRENT_SOURCE_DIR}/visp_compare.cc)
foreach(src ${benches})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(bench_${stem} ${src})
  target_link_libraries(bench_${stem} PRIVATE ulysse_core ulysse_sim benchmark::benchmark)
  target_compile_definitions(bench_${stem} PRIVATE
    ULYSSE_DATA_DIR="${ULYSSE_DATA_DIR}" ULYSSE_SHARED_DATA_DIR="${ULYSSE_SHARED_DATA_DIR}")
endforeach()
# The server's frame decoding: needs the server library (built with the server).
if(TARGET ulysse_server)
  target_link_libraries(bench_image_decode PRIVATE ulysse_server ulysse_sequence_messages)
else()
  set_target_properties(bench_image_decode PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()

# bench_ha (issue 11): the replicas, PostgreSQL and HAProxy of the `ha`
# tests (tests/support), driven for throughput and failover figures.
if(TARGET ulysse_server AND TARGET GTest::gtest)
  target_link_libraries(bench_ha PRIVATE ulysse_server ulysse_client ulysse_sequence_messages GTest::gtest)
  target_compile_definitions(bench_ha PRIVATE ULYSSE_BINARY_DIR="${CMAKE_BINARY_DIR}" ULYSSE_SOURCE_DIR="${ULYSSE_ROOT}")
  add_dependencies(bench_ha ulysse-server ulysse)
else()
  set_target_properties(bench_ha PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()

# bench_visp_compare (issue 3, d): ViSP's edge tracker side by side, when
# libvisp-dev is installed (scripts/setup --bench). VISPConfig.cmake sets
# CMAKE_CXX_STANDARD and appends -fopenmp -fPIC to CMAKE_CXX_FLAGS in the
# caller's scope; a function keeps that away from the other targets (the
# imported visp_* targets stay visible in this directory).
function(ulysse_find_visp)
  find_package(VISP QUIET COMPONENTS core me mbt)
  set(ULYSSE_VISP_FOUND ${VISP_FOUND} PARENT_SCOPE)
  set(ULYSSE_VISP_LIBRARIES ${VISP_LIBRARIES} PARENT_SCOPE)
  set(ULYSSE_VISP_VERSION ${VISP_VERSION_STRING} PARENT_SCOPE)
endfunction()
ulysse_find_visp()
if(ULYSSE_VISP_FOUND)
  message(STATUS "ViSP ${ULYSSE_VISP_VERSION} found: building bench_visp_compare")
  add_executable(bench_visp_compare ${CMAKE_CURRENT_SOURCE_DIR}/visp_compare.cc)
  target_link_libraries(bench_visp_compare PRIVATE ulysse_core opencv_imgcodecs ${ULYSSE_VISP_LIBRARIES})
  target_compile_definitions(bench_visp_compare PRIVATE ULYSSE_SHARED_DATA_DIR="${ULYSSE_SHARED_DATA_DIR}")
  # ViSP 3.5's headers are not valid C++20 (vpArray2D<Type>() as a constructor
  # name, rejected by GCC 12 in C++20): this one file is C++17.
  set_target_properties(bench_visp_compare PROPERTIES CXX_STANDARD 17)
endif()
