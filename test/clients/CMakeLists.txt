# Tests of clients/: the C++ client library, the viwid tool's readers,
# writers, evaluation and commands, the Python client, and the installed
# CMake package.
set(VIWID_CLIENT_TESTS
  ap_map_io_test.cc
  bearings_csv_test.cc
  eval_test.cc
  npy_test.cc
  tum_test.cc)
add_executable(viwid_clients_test ${VIWID_CLIENT_TESTS})
target_link_libraries(viwid_clients_test PRIVATE viwid_tool_core PkgConfig::LIBZIP
  GTest::gtest_main viwid_warnings)
gtest_discover_tests(viwid_clients_test DISCOVERY_TIMEOUT 30)

# Against the real daemon (process on ipc endpoints in a temporary directory):
# run vs daemon equivalence through the tool's own replay command.
add_executable(viwid_clients_daemon_test run_vs_daemon_test.cc)
target_link_libraries(viwid_clients_daemon_test PRIVATE viwid_tool_core viwid_client
  viwid_daemon_test_harness GTest::gtest_main viwid_warnings)
target_include_directories(viwid_clients_daemon_test PRIVATE ${PROJECT_SOURCE_DIR}/test/daemon)
gtest_discover_tests(viwid_clients_daemon_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
