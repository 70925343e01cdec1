file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(ulysse ${cli_srcs})
target_link_libraries(ulysse PRIVATE ulysse_core ulysse_sim CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json opencv_imgcodecs)
