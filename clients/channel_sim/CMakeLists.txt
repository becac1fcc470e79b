# viwid_channel_sim: synthetic multipath CSI (statistical and image-source
# geometric modes) for tests, benchmarks and the scenario simulator.
add_library(viwid_channel_sim STATIC
  src/channel_sim.cc
  src/geometric_paths.cc
  src/random_multipath.cc)
target_include_directories(viwid_channel_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(viwid_channel_sim PUBLIC viwid_csi Eigen3::Eigen PRIVATE viwid_warnings)
