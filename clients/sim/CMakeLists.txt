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
