# CSI frontend and channel simulator tests (GoogleTest, discovered by CTest).
add_executable(viwid_csi_tests
  array_geometry_test.cc
  array_presets_test.cc
  azimuth_search_test.cc
  bad_input_test.cc
  calibration_test.cc
  channel_sim_test.cc
  convention_test.cc
  fft2d_test.cc
  frontend_test.cc
  invariance_test.cc
  layout_detect_test.cc
  multipath_test.cc
  single_path_test.cc
  subcarriers_test.cc)
target_link_libraries(viwid_csi_tests PRIVATE viwid_csi viwid_channel_sim GTest::gtest_main viwid_warnings)
gtest_discover_tests(viwid_csi_tests TEST_PREFIX "csi." DISCOVERY_TIMEOUT 60)
