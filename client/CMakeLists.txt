file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
# The service's commands need the client library (and so gRPC).
set(ulysse_service_commands model session overlay health stream replay)
if(NOT ULYSSE_BUILD_SERVER)
  foreach(c ${ulysse_service_commands})
    list(REMOVE_ITEM cli_srcs ${CMAKE_CURRENT_SOURCE_DIR}/cli/${c}_command.cc)
  endforeach()
  list(REMOVE_ITEM cli_srcs ${CMAKE_CURRENT_SOURCE_DIR}/cli/service_util.cc)
endif()
# A library of its own: the service's tests speak to the server through it too.
list(REMOVE_ITEM cli_srcs ${CMAKE_CURRENT_SOURCE_DIR}/cli/sequence_messages.cc)
add_executable(ulysse ${cli_srcs})
target_link_libraries(ulysse PRIVATE ulysse_core ulysse_sim CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json opencv_imgcodecs)

if(ULYSSE_BUILD_SERVER)
  # ulysse::client: the C++ client library of the service; installed with its
  # headers (<ulysse/client.h>) and a CMake package (find_package(ulysse)).
  add_library(ulysse_client STATIC lib/client.cc)
  add_library(ulysse::client ALIAS ulysse_client)
  set_target_properties(ulysse_client PROPERTIES EXPORT_NAME client POSITION_INDEPENDENT_CODE ON)
  target_include_directories(ulysse_client PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/lib>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(ulysse_client PUBLIC ulysse_proto gRPC::grpc++ protobuf::libprotobuf Threads::Threads)
  install(TARGETS ulysse_client EXPORT ulysseTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES lib/ulysse/client.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ulysse)
  target_link_libraries(ulysse PRIVATE ulysse_client)

  # A sequence directory as session and frame messages (stream, replay, tests).
  add_library(ulysse_sequence_messages STATIC cli/sequence_messages.cc)
  target_link_libraries(ulysse_sequence_messages PUBLIC ulysse_core ulysse_proto ulysse_client opencv_imgcodecs)
  target_link_libraries(ulysse PRIVATE ulysse_sequence_messages)

  add_executable(ulysse_client_example examples/localize_once.cc)
  target_link_libraries(ulysse_client_example PRIVATE ulysse_client)
endif()
