// Bounded memory: 10^5 keyframes keep the number of parameter blocks,
// residual blocks and the prior dimension constant after warm-up. A cheap
// configuration (every odometry sample a keyframe, a 4-keyframe window, one
// LM iteration, two APs, few fixed rays) keeps the test short; the bookkeeping is the same.
#include <gtest/gtest.h>

#include "fixtures.h"
#include "viwid/estimator/smoother.h"
#include "viwid/estimator/tuning.h"

namespace viwid::est {
namespace {

TEST(BoundedMemory, HundredThousandKeyframesKeepTheProblemSizeConstant) {
  EstimatorOptions o;
  o.window_s = 1e9;
  o.max_keyframes = 4;
  o.keyframe_interval_s = 0.1;
  o.max_iterations = 1;
  // The pose covariance keeps no state across solves beyond fixed-size
  // matrices; at one iteration on 4 keyframes it would be ~45% of the
  // test's time (13.7 → 24.5 s).
  o.pose_covariance = false;
  EstimatorTuning tu;
  tu.max_fixed_rays_per_ap = 16;
  tu.maturity_min_age_s = 1.0;
  Estimator est(o, tu);
  const std::vector<Eigen::Vector3d> aps = {{0.0, 2.0, 2.5}, {1.0, -6.0, 2.5}};
#ifdef VIWID_SANITIZED
  // Under ASan (~35x slower here: ~500 s for 10^5 keyframes, the longest
  // test there) 10^4 keyframes: the same bookkeeping, 5000 keyframes past
  // warm-up, checked for memory errors; the normal suite runs the full 10^5.
  const int kKeyframes = 10000;
#else
  const int kKeyframes = 100000;
#endif
  const int kWarmUp = 5000;
  EstimatorStats at_warm_up;
  size_t fixed_rays_at_warm_up = 0;
  uint64_t solves_before = 0;
  for (int k = 0; k <= kKeyframes; ++k) {
    const double t = 0.1 * k;
    const int64_t t_ns = static_cast<int64_t>(k) * 100'000'000;
    const Eigen::Isometry3d pose = testing::CirclePose(t, 4.0, 0.5);
    for (size_t j = 0; j < aps.size(); ++j) {
      BearingMeasurement b;
      b.t_ns = t_ns;
      b.ap_id = testing::ApName(static_cast<int>(j));
      b.azimuth_rad = WrapAngle(testing::TrueAzimuth(pose, o.body_T_array, aps[j]) + 0.01 * std::sin(0.7 * k + j));
      est.AddBearing(b);
    }
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body = pose;
    est.AddOdometry(s);
    const EstimatorStats st = est.Stats();
    size_t fixed_rays = 0;
    for (const ApTrack& a : est.smoother().aps()) fixed_rays += a.fixed_rays.size();
    if (k == kWarmUp) {
      at_warm_up = st;
      fixed_rays_at_warm_up = fixed_rays;
      ASSERT_EQ(st.num_aps_active, 2u);
      for (const ApTrack& a : est.smoother().aps()) ASSERT_TRUE(a.mature);
      ASSERT_GT(st.prior_dimension, 0u);
    } else if (k > kWarmUp) {
      ASSERT_GT(st.solves, solves_before) << "k=" << k;
      ASSERT_EQ(st.num_parameter_blocks, at_warm_up.num_parameter_blocks) << "k=" << k;
      ASSERT_EQ(st.num_residual_blocks, at_warm_up.num_residual_blocks) << "k=" << k;
      ASSERT_EQ(st.prior_dimension, at_warm_up.prior_dimension) << "k=" << k;
      ASSERT_EQ(st.window_keyframes, at_warm_up.window_keyframes) << "k=" << k;
      ASSERT_EQ(fixed_rays, fixed_rays_at_warm_up) << "k=" << k;
    }
    solves_before = st.solves;
  }
  const EstimatorStats st = est.Stats();
  EXPECT_EQ(st.keyframes_marginalized, static_cast<uint64_t>(kKeyframes + 1 - st.window_keyframes));
  EXPECT_EQ(st.solve_failures, 0u);
  std::printf("after %d keyframes: %u parameter blocks, %u residual blocks, prior dimension %u\n",
              kKeyframes, st.num_parameter_blocks, st.num_residual_blocks, st.prior_dimension);
}

}  // namespace
}  // namespace viwid::est
