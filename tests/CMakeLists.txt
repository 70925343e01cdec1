include(GoogleTest)

# One test executable per *_test.cc file; the folder name prefixes it.
# Tests needing ../shared/data carry the label `external` (file name *_external_test.cc).
function(ulysse_add_tests folder)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  foreach(src ${tests})
    get_filename_component(stem ${src} NAME_WE)
    set(target ${folder}_${stem})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
    target_compile_definitions(${target} PRIVATE
      ULYSSE_DATA_DIR="${ULYSSE_DATA_DIR}"
      ULYSSE_SHARED_DATA_DIR="${ULYSSE_SHARED_DATA_DIR}"
      ULYSSE_BINARY_DIR="${CMAKE_BINARY_DIR}"
      ULYSSE_SOURCE_DIR="${ULYSSE_ROOT}")
    # One label each (gtest_discover_tests cannot pass a list): the folder, or
    # `external` for tests that need ../shared/data.
    set(label ${folder})
    if(stem MATCHES "_external_test$")
      set(label external)
    endif()
    # The `ha` tests each start PostgreSQL, three servers and a proxy: one
    # at a time, so that their failover deadlines do not compete for the cores.
    set(serial FALSE)
    if(folder STREQUAL "ha")
      set(serial TRUE)
    endif()
    gtest_discover_tests(${target} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60 RUN_SERIAL ${serial})
  endforeach()
endfunction()

ulysse_add_tests(core ulysse_core)
# Counts a simulated run's allocations (issue 12): it makes the run.
target_link_libraries(core_step_allocations_test PRIVATE ulysse_sim)
ulysse_add_tests(sim ulysse_sim)
ulysse_add_tests(cli ulysse_core ulysse_sim)
# The CLI tests run the real `ulysse` binary.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cc)
foreach(src ${cli_tests})
  get_filename_component(stem ${src} NAME_WE)
  add_dependencies(cli_${stem} ulysse)
endforeach()

if(ULYSSE_BUILD_SERVER)
  # The service: unit tests of its parts and end-to-end tests that start the
  # real ulysse-server binary on loopback.
  # Several replicas, one store (`ha`): real PostgreSQL, ulysse-server
  # replicas and HAProxy with deploy/haproxy/haproxy.cfg, on loopback.
  foreach(folder server ha)
    ulysse_add_tests(${folder} ulysse_server ulysse_client ulysse_sequence_messages ulysse_sim)
    file(GLOB folder_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
    foreach(src ${folder_tests})
      get_filename_component(stem ${src} NAME_WE)
      add_dependencies(${folder}_${stem} ulysse-server ulysse)
    endforeach()
  endforeach()

  # find_package(ulysse) as another project sees it: install this (built) tree
  # into a scratch prefix, build client/examples stand-alone against it, run it.
  add_test(NAME client_find_package COMMAND ${CMAKE_COMMAND}
    -DULYSSE_BUILD_DIR=${CMAKE_BINARY_DIR}
    -DEXAMPLE_SOURCE_DIR=${ULYSSE_ROOT}/client/examples
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_test
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/client/find_package_test.cmake)
  set_tests_properties(client_find_package PROPERTIES LABELS server TIMEOUT 240)
endif()
