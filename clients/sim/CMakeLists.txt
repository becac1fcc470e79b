# viwid_sim: scenario simulator (floor, path, truth, odometry, bearings, RSSI).
# Plain C++17/Eigen: no protobuf, no ZeroMQ.
add_library(viwid_sim
  src/bearing_model.cc
  src/floor_plan.cc
  src/odometry_model.cc
  src/path_generator.cc
  src/presets.cc
  src/rssi_model.cc
  src/scenario.cc
  src/stats.cc
  src/trajectory.cc
)
target_include_directories(viwid_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(viwid_sim PUBLIC Eigen3::Eigen PRIVATE viwid_warnings)

# Prints the statistics of a preset (docs/simulator.md: how to reproduce).
add_executable(viwid_sim_stats tools/sim_stats_main.cc)
target_link_libraries(viwid_sim_stats PRIVATE viwid_sim viwid_warnings)

# Raw CSI for a run (streaming), through the channel simulator. A separate
# library so that viwid_sim itself stays Eigen-only.
if(TARGET viwid_channel_sim)
  add_library(viwid_sim_csi src/csi_stream.cc)
  target_link_libraries(viwid_sim_csi PUBLIC viwid_sim viwid_channel_sim PRIVATE viwid_warnings)
  # CSI generation rate and what the frontend makes of it (docs/simulator.md);
  # a benchmark, so only with VIWID_BUILD_BENCHMARKS (the sanitizer builds of
  # deploy/test-reliability.sh turn that off).
  if(VIWID_BUILD_BENCHMARKS)
    add_executable(viwid_sim_csi_bench tools/sim_csi_bench_main.cc)
    target_link_libraries(viwid_sim_csi_bench PRIVATE viwid_sim_csi viwid_csi viwid_warnings)
  endif()
endif()
