# viwid_client: the C++ client library (publish sensor data, subscribe to what
# the daemon publishes, control requests). Installed with its headers and a
# CMake package config so other projects can
#   find_package(viwid REQUIRED)  target_link_libraries(app PRIVATE viwid::client)
add_library(viwid_client STATIC
  src/control.cc
  src/curve_keys.cc
  src/endpoints.cc
  src/publisher.cc
  src/socket_util.cc
  src/subscriber.cc)
add_library(viwid::client ALIAS viwid_client)
set_target_properties(viwid_client PROPERTIES EXPORT_NAME client)
target_include_directories(viwid_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# viwid_proto is public: the headers use the viwid.v1 message classes.
target_link_libraries(viwid_client
  PUBLIC viwid_proto
  PRIVATE viwid_io cppzmq viwid_warnings)

# --- installation (component "dev") ------------------------------------------
# The exported set holds viwid_client and the static libraries it needs at
# link time (viwid_proto, viwid_io). viwid_warnings appears in their link
# interfaces as $<LINK_ONLY:...> (static libraries carry private deps), so it
# is exported too; it adds no compile options to consumers.
include(CMakePackageConfigHelpers)
set(VIWID_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/viwid)

install(TARGETS viwid_client viwid_proto viwid_io viwid_warnings
  EXPORT viwidTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/viwid/client DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/viwid
  COMPONENT dev)
# The generated message headers (viwid/v1/*.pb.h) and their .proto sources.
install(DIRECTORY ${CMAKE_BINARY_DIR}/proto/gen/viwid/v1
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/viwid COMPONENT dev
  FILES_MATCHING PATTERN "*.pb.h")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/proto/viwid/v1
  DESTINATION ${CMAKE_INSTALL_DATADIR}/viwid/proto/viwid COMPONENT dev
  FILES_MATCHING PATTERN "*.proto")
install(EXPORT viwidTargets NAMESPACE viwid:: DESTINATION ${VIWID_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(cmake/viwidConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/viwidConfig.cmake
  INSTALL_DESTINATION ${VIWID_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/viwidConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/viwidConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/viwidConfigVersion.cmake DESTINATION ${VIWID_CMAKE_DIR}
  COMPONENT dev)
