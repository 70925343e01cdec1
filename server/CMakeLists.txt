# The localization service: plain logic in ulysse_server (testable without a
# network), the gRPC layer on top of it, and the ulysse-server binary.
file(GLOB server_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM server_srcs ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
find_package(PostgreSQL REQUIRED)  # libpq, for the shared store (--store postgresql://...)
# lodepng ships neither a pkg-config file nor a CMake package.
find_path(LODEPNG_INCLUDE_DIR lodepng.h REQUIRED)
find_library(LODEPNG_LIBRARY lodepng REQUIRED)

add_library(ulysse_server STATIC ${server_srcs})
target_include_directories(ulysse_server PUBLIC ${ULYSSE_ROOT})
target_link_libraries(ulysse_server PUBLIC
  ulysse_proto ulysse_core gRPC::grpc++ gRPC::grpc++_reflection protobuf::libprotobuf
  SQLite::SQLite3 prometheus-cpp::core prometheus-cpp::pull OpenSSL::Crypto
  yaml-cpp CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::ISAL ${LODEPNG_LIBRARY} PostgreSQL::PostgreSQL
  Threads::Threads)
target_include_directories(ulysse_server PRIVATE ${LODEPNG_INCLUDE_DIR})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
  add_executable(ulysse-server main.cc)
  target_link_libraries(ulysse-server PRIVATE ulysse_server)
  install(TARGETS ulysse-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
