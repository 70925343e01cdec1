# ctest `client_find_package`: what another project sees of an installed
# ulysse. Installs the (already built) build tree into a scratch prefix,
# configures and builds client/examples as a stand-alone project against it
# (find_package(ulysse) + ulysse::client, nothing from the source tree), runs
# the example, and removes the scratch folder. A package config that misses a
# dependency (find_dependency of gRPC, protobuf...) fails the configure step.
#
#   cmake -DULYSSE_BUILD_DIR=... -DEXAMPLE_SOURCE_DIR=... -DWORK_DIR=...
#         -DGENERATOR=... -DCXX_COMPILER=... -P find_package_test.cmake
cmake_minimum_required(VERSION 3.25)
foreach(v ULYSSE_BUILD_DIR EXAMPLE_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "find_package_test: -D${v}=... is required")
  endif()
endforeach()

set(prefix ${WORK_DIR}/prefix)
set(example_build ${WORK_DIR}/build)

# Runs a command; on failure removes the scratch folder and fails with its output.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 150)
  if(NOT rc EQUAL 0)
    file(REMOVE_RECURSE ${WORK_DIR})
    message(FATAL_ERROR "find_package_test: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "find_package_test: ${what}: ok")
endfunction()
function(fail text)
  file(REMOVE_RECURSE ${WORK_DIR})
  message(FATAL_ERROR "find_package_test: ${text}")
endfunction()

# The install needs the built artifacts: this runs after the build (scripts/test).
foreach(artifact client/libulysse_client.a proto/libulysse_proto.a server/ulysse-server)
  if(NOT EXISTS ${ULYSSE_BUILD_DIR}/${artifact})
    fail("${ULYSSE_BUILD_DIR}/${artifact} is not built; build the tree first (scripts/build)")
  endif()
endforeach()

file(REMOVE_RECURSE ${WORK_DIR})
run("install" ${CMAKE_COMMAND} --install ${ULYSSE_BUILD_DIR} --prefix ${prefix})
file(GLOB_RECURSE config ${prefix}/*/ulysseConfig.cmake)
if(NOT config)
  fail("no ulysseConfig.cmake installed under ${prefix}")
endif()

# Only the installed prefix may provide ulysse: no package registry, no
# environment prefixes.
run("configure the example" ${CMAKE_COMMAND} -S ${EXAMPLE_SOURCE_DIR} -B ${example_build} -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
file(STRINGS ${example_build}/CMakeCache.txt ulysse_dir REGEX "^ulysse_DIR:")
string(FIND "${ulysse_dir}" "${prefix}/" at)
if(NOT at GREATER -1)
  fail("the example found ulysse outside the install prefix: ${ulysse_dir}")
endif()
run("build the example" ${CMAKE_COMMAND} --build ${example_build} -j 2)

set(exe ${example_build}/localize_once)
execute_process(COMMAND ${exe} --help RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 20)
if(NOT rc EQUAL 0 OR NOT out MATCHES "usage: ")
  fail("`localize_once --help`: exit ${rc}, stdout '${out}', stderr '${err}' (expected 0 and the usage)")
endif()
# Against nothing (a closed loopback port): the gRPC runtime links and runs,
# and the failure is reported.
execute_process(COMMAND ${exe} 127.0.0.1:1 none.cao none.png 500 500 320 240 640 480 "0 0 0 0 0 0 1"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 30)
if(NOT rc EQUAL 1 OR NOT err MATCHES "server not serving")
  fail("`localize_once 127.0.0.1:1 ...`: exit ${rc}, stderr '${err}' (expected 1 and 'server not serving')")
endif()
message(STATUS "find_package_test: the example ran: ${err}")

file(REMOVE_RECURSE ${WORK_DIR})
