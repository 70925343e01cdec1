# Stand-alone build of the example against an installed ulysse:
#   cmake -S client/examples -B build-example -DCMAKE_PREFIX_PATH=<ulysse install prefix>
cmake_minimum_required(VERSION 3.25)
project(ulysse_client_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(ulysse REQUIRED)
add_executable(localize_once localize_once.cc)
target_link_libraries(localize_once PRIVATE ulysse::client)
