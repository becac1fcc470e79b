# Tests of clients/: the C++ client library, the viwid tool's readers,
# writers, evaluation and commands, the Python client, and the installed
# CMake package.
set(VIWID_CLIENT_TESTS
  ap_map_io_test.cc
  client_lib_test.cc
  bearings_csv_test.cc
  array_check_test.cc
  eval_test.cc
  cli_test.cc
  import_test.cc
  logging_test.cc
  nexmon_frame_test.cc
  nexmon_pcap_test.cc
  npy_test.cc
  simulate_test.cc
  tum_test.cc
  view_state_test.cc)
add_executable(viwid_clients_test ${VIWID_CLIENT_TESTS})
target_link_libraries(viwid_clients_test PRIVATE viwid_tool_core PkgConfig::LIBZIP PkgConfig::PCAP
  GTest::gtest_main viwid_warnings)
target_include_directories(viwid_clients_test PRIVATE ${PROJECT_SOURCE_DIR}/test/csi_frontend)
gtest_discover_tests(viwid_clients_test TEST_PREFIX "clients." DISCOVERY_TIMEOUT 30)

# Against the real daemon (process on ipc endpoints in a temporary directory):
# run vs daemon equivalence through the tool's own replay command, and the
# live nexmon bridge (the real viwid binary) feeding it over loopback UDP.
add_executable(viwid_clients_daemon_test run_vs_daemon_test.cc nexmon_bridge_test.cc)
target_link_libraries(viwid_clients_daemon_test PRIVATE viwid_tool_core viwid_client
  viwid_daemon_test_harness PkgConfig::PCAP GTest::gtest_main viwid_warnings)
target_include_directories(viwid_clients_daemon_test PRIVATE ${PROJECT_SOURCE_DIR}/test/daemon)
target_compile_definitions(viwid_clients_daemon_test PRIVATE VIWID_TOOL_PATH="$<TARGET_FILE:viwid>")
add_dependencies(viwid_clients_daemon_test viwid)
gtest_discover_tests(viwid_clients_daemon_test TEST_PREFIX "clients." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120)

# `viwid view` in a real browser (Debian's chromium, headless, over the
# DevTools protocol on a pipe) against the real viwid binary and viwidd.
# Screenshots: <build>/test-output/view/*.png (the CI artifact).
add_executable(viwid_view_browser_test view_browser_test.cc headless_browser.cc)
target_link_libraries(viwid_view_browser_test PRIVATE viwid_tool_core viwid_client
  viwid_daemon_test_harness GTest::gtest_main viwid_warnings)
target_include_directories(viwid_view_browser_test PRIVATE ${PROJECT_SOURCE_DIR}/test/daemon)
target_compile_definitions(viwid_view_browser_test PRIVATE
  VIWID_TOOL_PATH="$<TARGET_FILE:viwid>"
  VIWID_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(viwid_view_browser_test viwid)
gtest_discover_tests(viwid_view_browser_test TEST_PREFIX "clients." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120 LABELS browser)
# Not a test (not registered): a screenshot of a running view, for the docs.
add_executable(viwid_view_screenshot view_screenshot.cc headless_browser.cc)
target_link_libraries(viwid_view_screenshot PRIVATE viwid_proto viwid_warnings)

# The Python client against a real viwidd (Debian's /usr/bin/python3: the
# python3 on PATH may lack python3-zmq and python3-protobuf).
add_test(NAME clients.python_client
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/client_test.py $<TARGET_FILE:viwidd>)
set_tests_properties(clients.python_client PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 90)

# `viwid import --rosbag` on bags written by the test through Debian's
# python3-rosbag (rosbag_import_test.py: odometry, CSI, frontend bearings, run, errors).
add_test(NAME clients.rosbag_import
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/rosbag_import_test.py
          $<TARGET_FILE:viwid>)
set_tests_properties(clients.rosbag_import PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 120)

# The Python client with CurveZMQ keys (written by the real `viwid keygen`).
add_test(NAME clients.python_curve
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/curve_test.py $<TARGET_FILE:viwidd>
          $<TARGET_FILE:viwid>)
set_tests_properties(clients.python_curve PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 90)

# The installed package: find_package(viwid) + viwid::client from a project
# outside this tree, against a temporary install prefix.
add_test(NAME clients.install_find_package
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
          -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
set_tests_properties(clients.install_find_package PROPERTIES TIMEOUT 120)
