# Estimator tests. Each file tests one unit; the nonlinear runs use the
# project's scenario simulator (viwid_sim) where it is available.
set(VIWID_EST_TESTS
  factors_test
  marginalization_test
  ap_init_test
  ap_eviction_test
  bounded_memory_test
  dormancy_test
  estimator_smoke_test
  fixed_ray_sigma_test
  fixed_ray_information_test
  fixed_ray_covariance_test
  prior_place_history_test
  pose_covariance_test
  vertical_test
  turn_consistency_test
  near_ray_test
)
foreach(t ${VIWID_EST_TESTS})
  add_executable(est_${t} ${t}.cc)
  target_link_libraries(est_${t} PRIVATE viwid_estimator GTest::gtest_main viwid_warnings)
  gtest_discover_tests(est_${t} DISCOVERY_TIMEOUT 60)
endforeach()

# Scenario runner shared by the nonlinear tests and the accuracy benchmark.
if(TARGET viwid_sim)
  add_library(viwid_est_testkit STATIC sim_runner.cc biased_stretch.cc)
  target_include_directories(viwid_est_testkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(viwid_est_testkit PUBLIC viwid_estimator viwid_sim PRIVATE viwid_warnings)
endif()

# Tests on simulated runs (need the scenario simulator).
if(TARGET viwid_est_testkit)
  foreach(t nonlinear_test pose_covariance_sim_test recovery_test)
    add_executable(est_${t} ${t}.cc)
    target_link_libraries(est_${t} PRIVATE viwid_est_testkit GTest::gtest_main viwid_warnings)
    gtest_discover_tests(est_${t} DISCOVERY_TIMEOUT 60)
  endforeach()
endif()
