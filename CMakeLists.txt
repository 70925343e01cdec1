cmake_minimum_required(VERSION 3.25)
project(ulysse VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(ULYSSE_BUILD_TESTS "Build the tests" ON)
option(ULYSSE_BUILD_BENCH "Build the benchmarks" ON)
option(ULYSSE_BUILD_SERVER "Build the gRPC server and client" ON)

add_compile_options(-Wall -Wextra)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs ximgproc)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Every target includes from the repository root: #include "core/geometry/rigid3.h".
set(ULYSSE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(ULYSSE_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(ULYSSE_SHARED_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared/data)

if(ULYSSE_BUILD_SERVER)
  # Debian 12: gRPC ships a CMake config (which itself finds Protobuf through
  # CMake's FindProtobuf module); prometheus-cpp too; SQLite via FindSQLite3.
  include(GNUInstallDirs)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  find_package(SQLite3 REQUIRED)
  find_package(prometheus-cpp CONFIG REQUIRED)
  find_package(Threads REQUIRED)
endif()
option(ULYSSE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

add_subdirectory(core)
add_subdirectory(sim)
if(ULYSSE_BUILD_SERVER)
  add_subdirectory(proto)
  add_subdirectory(server)
endif()
add_subdirectory(client)

if(ULYSSE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ULYSSE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(ULYSSE_BUILD_SERVER)
  # find_package(ulysse) + ulysse::client for other projects.
  include(CMakePackageConfigHelpers)
  install(EXPORT ulysseTargets NAMESPACE ulysse:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ulysse)
  configure_package_config_file(cmake/ulysseConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/ulysseConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ulysse)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ulysseConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ulysseConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/ulysseConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ulysse)
endif()
if(ULYSSE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
