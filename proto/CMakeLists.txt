# C++ code generated from the .proto files (protoc + grpc_cpp_plugin) into the
# build tree; included as "ulysse/v1/localizer.pb.h".
set(proto_root ${CMAKE_CURRENT_SOURCE_DIR})
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen_dir})
get_target_property(grpc_cpp_plugin gRPC::grpc_cpp_plugin IMPORTED_LOCATION_NONE)
if(NOT grpc_cpp_plugin)
  find_program(grpc_cpp_plugin grpc_cpp_plugin REQUIRED)
endif()

set(ulysse_protos ulysse/v1/localizer.proto ulysse/internal/state.proto grpc/health/v1/health.proto)
set(ulysse_grpc_protos ulysse/v1/localizer.proto grpc/health/v1/health.proto)
set(gen_srcs "")
set(gen_hdrs "")
foreach(proto ${ulysse_protos})
  string(REGEX REPLACE "\\.proto$" "" stem ${proto})
  set(outs ${gen_dir}/${stem}.pb.cc ${gen_dir}/${stem}.pb.h)
  set(grpc_args "")
  list(FIND ulysse_grpc_protos ${proto} is_grpc)
  if(NOT is_grpc EQUAL -1)
    list(APPEND outs ${gen_dir}/${stem}.grpc.pb.cc ${gen_dir}/${stem}.grpc.pb.h)
    set(grpc_args --grpc_out=${gen_dir} --plugin=protoc-gen-grpc=${grpc_cpp_plugin})
  endif()
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc --cpp_out=${gen_dir} ${grpc_args} -I ${proto_root} ${proto_root}/${proto}
    DEPENDS ${proto_root}/${proto} protobuf::protoc
    COMMENT "protoc ${proto}"
    VERBATIM)
  foreach(out ${outs})
    if(out MATCHES "\\.cc$")
      list(APPEND gen_srcs ${out})
    else()
      list(APPEND gen_hdrs ${out})
    endif()
  endforeach()
endforeach()

add_library(ulysse_proto STATIC ${gen_srcs} ${gen_hdrs})
# Generated code is not ours to keep -Wextra clean.
target_compile_options(ulysse_proto PRIVATE -w)
set_target_properties(ulysse_proto PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME proto)
target_include_directories(ulysse_proto PUBLIC
  $<BUILD_INTERFACE:${gen_dir}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ulysse_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

install(TARGETS ulysse_proto EXPORT ulysseTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${gen_dir}/ulysse/v1/localizer.pb.h ${gen_dir}/ulysse/v1/localizer.grpc.pb.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ulysse/v1)
install(FILES ${gen_dir}/grpc/health/v1/health.pb.h ${gen_dir}/grpc/health/v1/health.grpc.pb.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grpc/health/v1)
install(FILES ${proto_root}/ulysse/v1/localizer.proto DESTINATION ${CMAKE_INSTALL_DATADIR}/ulysse/proto/ulysse/v1)
