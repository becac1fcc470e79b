# daemon/: viwid_daemon (sockets, threads, queues, translation, persistence,
# systemd notification) and the viwidd executable.
add_library(viwid_daemon STATIC
  src/checkpointer.cc
  src/command.cc
  src/control_loop.cc
  src/counters.cc
  src/daemon.cc
  src/endpoint_policy.cc
  src/estimator_loop.cc
  src/ingest_loop.cc
  src/map_path.cc
  src/notifier.cc
  src/pipeline.cc
  src/pipeline_options.cc
  src/publisher_loop.cc
  src/shared_state.cc
  src/status_builder.cc
  src/time_ordering.cc
  src/translate.cc
  src/zap_handler.cc
  src/zap_protocol.cc)
target_include_directories(viwid_daemon PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(viwid_daemon
  PUBLIC viwid_io viwid_proto viwid_estimator viwid_csi Eigen3::Eigen
  PRIVATE viwid_warnings cppzmq glog::glog PkgConfig::SYSTEMD)

add_executable(viwidd src/main.cc)
target_link_libraries(viwidd PRIVATE viwid_daemon viwid_io gflags glog::glog viwid_warnings)
install(TARGETS viwidd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
