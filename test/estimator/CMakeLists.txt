# Estimator tests. Each file tests one unit; the nonlinear runs use the
# project's scenario simulator (viwid_sim) where it is available.
set(VIWID_EST_TESTS
  factors_test
  marginalization_test
  estimator_smoke_test
)
foreach(t ${VIWID_EST_TESTS})
  add_executable(est_${t} ${t}.cc)
  target_link_libraries(est_${t} PRIVATE viwid_estimator GTest::gtest_main viwid_warnings)
  gtest_discover_tests(est_${t} DISCOVERY_TIMEOUT 60)
endforeach()
