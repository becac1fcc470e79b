# Tests of viwid_sim (scenario simulator). One executable, one file per unit.
add_executable(viwid_sim_test
  bearing_model_test.cc
  floor_plan_test.cc
  geometry_test.cc
  odometry_model_test.cc
  rssi_model_test.cc
  scenario_test.cc
  trajectory_test.cc)
target_link_libraries(viwid_sim_test PRIVATE viwid_sim viwid_warnings GTest::gtest_main)
gtest_discover_tests(viwid_sim_test TEST_PREFIX "sim." DISCOVERY_TIMEOUT 60)

# Raw CSI through the channel simulator and the project's frontend.
if(TARGET viwid_sim_csi)
  add_executable(viwid_sim_csi_test csi_stream_test.cc)
  target_link_libraries(viwid_sim_csi_test PRIVATE viwid_sim_csi viwid_csi viwid_warnings GTest::gtest_main)
  gtest_discover_tests(viwid_sim_csi_test TEST_PREFIX "sim." DISCOVERY_TIMEOUT 60)
endif()
