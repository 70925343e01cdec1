# Each bench/*.cc is one benchmark executable (Google Benchmark or a plain report tool).
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(src ${benches})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(bench_${stem} ${src})
  target_link_libraries(bench_${stem} PRIVATE ulysse_core ulysse_sim benchmark::benchmark)
  target_compile_definitions(bench_${stem} PRIVATE
    ULYSSE_DATA_DIR="${ULYSSE_DATA_DIR}" ULYSSE_SHARED_DATA_DIR="${ULYSSE_SHARED_DATA_DIR}")
endforeach()
