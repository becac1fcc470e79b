# viwid_soak: hours of simulated data through a real viwidd (issue 8, "Soak
# test"; docs/perf/report.md). A benchmark-style tool, never run by ctest.
if(TARGET viwid_daemon_test_harness AND TARGET viwid_daemon_sim_feed)
  add_executable(viwid_soak soak_bench.cc envelope_stream.cc se2_alignment.cc)
  target_link_libraries(viwid_soak PRIVATE viwid_daemon_test_harness viwid_daemon_sim_feed
                        viwid_bench_measure viwid_proto viwid_warnings)
endif()
