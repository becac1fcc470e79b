# viwid_estimator: the fixed-lag WiFi-bearing + odometry smoother (DESIGN §5).
# Plain C++/Eigen/Ceres; no protobuf, no ZeroMQ. Autodiff factors live in
# their own translation units so that an edit recompiles little.
add_library(viwid_estimator
  src/estimator.cc
  src/smoother.cc
  src/window_policy.cc
  src/measurement_model.cc
  src/prior_blocks.cc
  src/problem_builder.cc
  src/window_marginalization.cc
  src/ap_life_cycle.cc
  src/ap_eviction.cc
  src/fixed_ray_set.cc
  src/prior_place_history.cc
  src/odometry_buffer.cc
  src/marginalization.cc
  src/pose.cc
  src/pose_covariance.cc
  src/block_covariance.cc
  src/bearing_thinning.cc
  src/turn_consistency.cc
  src/ap_initializer.cc
  src/fixed_ray_sigma.cc
  src/fixed_ray_information.cc
  src/factors/odometry_factor.cc
  src/factors/bearing_factor.cc
  src/factors/fixed_ray_factor.cc
  src/factors/pose_prior_factor.cc
  src/factors/position_prior_factor.cc
  src/factors/marginal_prior_factor.cc
  src/factors/vertical_factor.cc
)
target_include_directories(viwid_estimator PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(viwid_estimator PUBLIC Ceres::ceres Eigen3::Eigen glog::glog
                      PRIVATE viwid_warnings)
