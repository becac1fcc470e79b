# viwid_proto: the generated C++ classes of the public API (proto/viwid/v1).
# viwid_io: helpers every program shares — recording reader/writer, input
# validators, configuration loading. Neither knows about ZeroMQ.
set(VIWID_PROTO_FILES
  viwid/v1/geometry.proto
  viwid/v1/sensors.proto
  viwid/v1/estimates.proto
  viwid/v1/envelope.proto
  viwid/v1/recording.proto
  viwid/v1/status.proto
  viwid/v1/control.proto
  viwid/v1/config.proto)

set(VIWID_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${VIWID_PROTO_OUT})
set(VIWID_PROTO_SRCS)
set(VIWID_PROTO_ABS)
foreach(p ${VIWID_PROTO_FILES})
  string(REGEX REPLACE "\\.proto$" "" stem ${p})
  list(APPEND VIWID_PROTO_SRCS ${VIWID_PROTO_OUT}/${stem}.pb.cc)
  list(APPEND VIWID_PROTO_ABS ${CMAKE_CURRENT_SOURCE_DIR}/${p})
endforeach()
set(VIWID_PROTO_HDRS ${VIWID_PROTO_SRCS})
list(TRANSFORM VIWID_PROTO_HDRS REPLACE "\\.pb\\.cc$" ".pb.h")

add_custom_command(
  OUTPUT ${VIWID_PROTO_SRCS} ${VIWID_PROTO_HDRS}
  COMMAND protobuf::protoc --cpp_out=${VIWID_PROTO_OUT}
          -I${CMAKE_CURRENT_SOURCE_DIR} ${VIWID_PROTO_FILES}
  DEPENDS ${VIWID_PROTO_ABS}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Generating C++ from the viwid.v1 protos"
  VERBATIM)

add_library(viwid_proto STATIC ${VIWID_PROTO_SRCS})
# protoc's files each define file-local tables of the same names: they cannot
# share a unity translation unit (the sanitizer builds use unity builds).
set_target_properties(viwid_proto PROPERTIES UNITY_BUILD OFF)
target_include_directories(viwid_proto PUBLIC
  $<BUILD_INTERFACE:${VIWID_PROTO_OUT}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(viwid_proto PUBLIC protobuf::libprotobuf)

# Python classes for the Python client (clients/python), generated into the build tree.
set(VIWID_PY_OUT ${CMAKE_BINARY_DIR}/python)
set(VIWID_PY_SRCS ${VIWID_PROTO_FILES})
list(TRANSFORM VIWID_PY_SRCS REPLACE "\\.proto$" "_pb2.py")
list(TRANSFORM VIWID_PY_SRCS PREPEND ${VIWID_PY_OUT}/)
add_custom_command(
  OUTPUT ${VIWID_PY_SRCS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VIWID_PY_OUT}
  COMMAND protobuf::protoc --python_out=${VIWID_PY_OUT}
          -I${CMAKE_CURRENT_SOURCE_DIR} ${VIWID_PROTO_FILES}
  DEPENDS ${VIWID_PROTO_ABS}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Generating Python from the viwid.v1 protos"
  VERBATIM)
add_custom_target(viwid_proto_python ALL DEPENDS ${VIWID_PY_SRCS})
set(VIWID_PYTHON_PROTO_DIR ${VIWID_PY_OUT} PARENT_SCOPE)

# Shared helpers: recording reader/writer, input validators, configuration.
add_library(viwid_io STATIC
  src/config.cc
  src/curve_keys.cc
  src/map_file.cc
  src/paths.cc
  src/temp_dir.cc
  src/recording_reader.cc
  src/recording_writer.cc
  src/validate.cc
  src/validate_sensors.cc
  src/version.cc)
target_include_directories(viwid_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Eigen only for the covariance check of the validators (header-only, private).
target_link_libraries(viwid_io PUBLIC viwid_proto PRIVATE viwid_warnings ZLIB::ZLIB Eigen3::Eigen)
target_compile_definitions(viwid_io PRIVATE VIWID_VERSION_STRING="${PROJECT_VERSION}")
