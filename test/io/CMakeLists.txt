# Tests of viwid_io (validators, configuration, endpoints, recordings, map
# files) and of the wire messages themselves. One executable, one file per unit.
add_executable(viwid_io_test
  config_test.cc
  map_file_test.cc
  paths_test.cc
  recording_test.cc
  roundtrip_test.cc
  validate_test.cc)
target_link_libraries(viwid_io_test PRIVATE viwid_io viwid_warnings GTest::gtest_main)
gtest_discover_tests(viwid_io_test TEST_PREFIX "io." DISCOVERY_TIMEOUT 60)
