# viwidd benchmark: a real daemon fed 100 Hz odometry + 4 APs x 100 CSI/s
# (docs/daemon.md, "Benchmark"). Built with the project, never run by ctest.
# bench_measure (process CPU/memory from /proc, percentiles, slopes) is shared
# with the soak (test/bench/soak).
add_library(viwid_bench_measure STATIC bench_measure.cc)
target_link_libraries(viwid_bench_measure PRIVATE viwid_warnings)
target_include_directories(viwid_bench_measure PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET viwid_daemon_test_harness AND TARGET viwid_daemon_sim_feed)
  add_executable(daemon_bench daemon_bench.cc)
  target_link_libraries(daemon_bench PRIVATE viwid_daemon_test_harness viwid_daemon_sim_feed
                        viwid_bench_measure viwid_proto viwid_warnings)
endif()
