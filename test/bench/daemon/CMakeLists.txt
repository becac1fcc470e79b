# viwidd benchmark: a real daemon fed 100 Hz odometry + 4 APs x 100 CSI/s
# (docs/daemon.md, "Benchmark"). Built with the project, never run by ctest.
if(TARGET viwid_daemon_test_harness AND TARGET viwid_daemon_sim_feed)
  add_executable(daemon_bench daemon_bench.cc)
  target_link_libraries(daemon_bench PRIVATE viwid_daemon_test_harness viwid_daemon_sim_feed
                        viwid_proto viwid_warnings)
endif()
