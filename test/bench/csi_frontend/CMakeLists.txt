# CSI frontend benchmarks (never run by ctest):
#   csi_bench     Google Benchmark throughput of (a)-(d) for 4x234 and 4x52
#   csi_accuracy  median bearing error of each algorithm on one multipath set
add_executable(csi_accuracy csi_accuracy.cc)
target_link_libraries(csi_accuracy PRIVATE viwid_csi viwid_channel_sim viwid_warnings)
add_executable(csi_bench csi_bench.cc)
target_link_libraries(csi_bench PRIVATE viwid_csi viwid_channel_sim benchmark::benchmark viwid_warnings)
