# Tests of the daemon: unit tests of its socket-free parts, and integration
# tests that run the real viwidd process over real ZeroMQ ipc sockets. All
# carry the label "daemon"; the target viwid_daemon_tests builds just them
# (and viwidd), for the ThreadSanitizer build (deploy/test-reliability.sh).
set(VIWID_DAEMON_UNIT_TESTS
  time_ordering_test
  queues_test
  endpoint_policy_test
  zap_protocol_test
  translate_test
  map_path_test)
foreach(t ${VIWID_DAEMON_UNIT_TESTS})
  add_executable(daemon_${t} ${t}.cc)
  target_link_libraries(daemon_${t} PRIVATE viwid_daemon viwid_io GTest::gtest_main viwid_warnings)
  gtest_discover_tests(daemon_${t} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS daemon)
endforeach()

# Integration tests: the real viwidd over real sockets.
add_library(viwid_daemon_test_harness STATIC daemon_harness.cc)
target_link_libraries(viwid_daemon_test_harness PUBLIC viwid_proto cppzmq
                      PRIVATE viwid_warnings)
target_compile_definitions(viwid_daemon_test_harness PRIVATE VIWIDD_PATH="$<TARGET_FILE:viwidd>")
target_include_directories(viwid_daemon_test_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(viwid_daemon_test_harness viwidd)
set(VIWID_DAEMON_PROCESS_TESTS
  daemon_lifecycle_test
  daemon_bad_input_test
  daemon_notify_test)
foreach(t ${VIWID_DAEMON_PROCESS_TESTS})
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE viwid_daemon_test_harness viwid_io GTest::gtest_main
                        viwid_warnings)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS daemon)
endforeach()

# CurveZMQ: the real viwidd with keys, the client library and the tool as
# clients over real TCP sockets.
foreach(t daemon_curve_test daemon_curve_start_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE viwid_daemon_test_harness viwid_tool_core viwid_client viwid_io
                        GTest::gtest_main viwid_warnings)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/test/clients)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
endforeach()

# Simulated robot input (viwid_sim + viwid_channel_sim) for tests and the bench.
add_library(viwid_daemon_sim_feed STATIC sim_feed.cc)
target_link_libraries(viwid_daemon_sim_feed PUBLIC viwid_sim viwid_channel_sim viwid_daemon viwid_proto
                      PRIVATE viwid_warnings)
target_include_directories(viwid_daemon_sim_feed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(daemon_turn_consistency_pipeline_test turn_consistency_pipeline_test.cc)
target_link_libraries(daemon_turn_consistency_pipeline_test PRIVATE viwid_daemon viwid_daemon_sim_feed
                      viwid_io GTest::gtest_main viwid_warnings)
gtest_discover_tests(daemon_turn_consistency_pipeline_test DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 120 LABELS daemon)

add_executable(daemon_pipeline_test pipeline_test.cc)
target_link_libraries(daemon_pipeline_test PRIVATE viwid_daemon viwid_daemon_sim_feed
                      viwid_daemon_test_harness viwid_io GTest::gtest_main viwid_warnings)
gtest_discover_tests(daemon_pipeline_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS daemon)

# Process tests that also need the simulated feed or the in-process pipeline.
foreach(t daemon_end_to_end_test daemon_persistence_test daemon_load_test daemon_turn_check_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE viwid_daemon viwid_daemon_sim_feed viwid_daemon_test_harness
                        viwid_io GTest::gtest_main viwid_warnings)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS daemon)
endforeach()

# (daemon_turn_consistency_pipeline_test runs no threads of its own, nothing
# for TSan to check: it runs in the normal and ASan suites only.)
add_custom_target(viwid_daemon_tests)
foreach(t ${VIWID_DAEMON_UNIT_TESTS})
  add_dependencies(viwid_daemon_tests daemon_${t})
endforeach()
add_dependencies(viwid_daemon_tests viwidd ${VIWID_DAEMON_PROCESS_TESTS} daemon_pipeline_test
                 daemon_end_to_end_test daemon_persistence_test daemon_load_test
                 daemon_turn_check_test)

# Fault injection against the real viwidd (docs/daemon.md, "Faults").
add_library(viwid_daemon_fault_helpers STATIC fault_helpers.cc)
target_link_libraries(viwid_daemon_fault_helpers PUBLIC viwid_daemon_sim_feed
                      viwid_daemon_test_harness viwid_io PRIVATE viwid_warnings)
foreach(t daemon_fault_state_dir_test daemon_fault_kill_test daemon_fault_producer_test
          daemon_fault_clock_test daemon_fault_ap_return_test daemon_fault_ap_flood_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE viwid_daemon_fault_helpers GTest::gtest_main viwid_warnings)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endforeach()
