# Estimator benchmarks (never run by ctest).
#   viwid_bench_estimator_latency — Google Benchmark: update latency vs window
#                                    length and AP count.
#   viwid_bench_estimator_accuracy — simulated office runs scored online
#                                    (docs/estimator.md has the tables).
#   viwid_bench_estimator_trace    — one run as a per-AP time series (diagnosis).
#   viwid_bench_validation          — validation-format directories and simulator
#                                    runs through `viwid run`'s path, one table
#                                    (and --sweep, --inject).
#   viwid_bench_estimator_linear_oracle — linear vs square with bearings edited
#                                    by the truth (diagnosis of the linear array).
if(TARGET viwid_est_testkit)
  add_library(viwid_est_bench_config STATIC bench_config.cc)
  target_link_libraries(viwid_est_bench_config PUBLIC viwid_est_testkit viwid_tool_logging
                        PRIVATE viwid_warnings)
  add_executable(viwid_bench_estimator_accuracy accuracy_bench.cc)
  target_link_libraries(viwid_bench_estimator_accuracy PRIVATE viwid_est_bench_config viwid_warnings)
  add_executable(viwid_bench_estimator_trace trace_bench.cc validation_runs.cc)
  target_link_libraries(viwid_bench_estimator_trace PRIVATE viwid_daemon viwid_tool_core viwid_est_bench_config viwid_warnings)
  add_executable(viwid_bench_estimator_linear_oracle linear_oracle_bench.cc)
  target_link_libraries(viwid_bench_estimator_linear_oracle PRIVATE viwid_est_bench_config
                        viwid_warnings)
endif()
if(TARGET viwid_est_testkit)
  add_executable(viwid_bench_estimator_latency latency_bench.cc)
  target_link_libraries(viwid_bench_estimator_latency PRIVATE viwid_est_testkit viwid_tool_logging
                        benchmark::benchmark viwid_warnings)
endif()
if(TARGET viwid_tool_core AND TARGET viwid_est_bench_config)
  add_executable(viwid_bench_validation validation_bench.cc validation_runs.cc validation_score.cc)
  target_link_libraries(viwid_bench_validation PRIVATE viwid_tool_core viwid_est_bench_config viwid_warnings)
endif()
