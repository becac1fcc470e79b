// An AP unseen for ap_dormant_after_s leaves the window into the persistent
// map (its marginal: mean + covariance), is eliminated from the
// marginalization prior (with its bias), and
// comes back with the map entry as its only prior when seen again; its
// bias's marginal goes with the entry. A map loaded from a checkpoint is used
// the same way.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <functional>

#include "fixtures.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {
namespace {

using testing::CirclePose;
using testing::TrueAzimuth;

const std::vector<Eigen::Vector3d> kAps = {{2.0, 3.0, 2.5}, {-3.0, -2.0, 2.5}};

// Circle at 0.5 m/s; AP 0 is heard only outside [60 s, 140 s), its bearings
// offset by bias0 (rad).
void Drive(Estimator* est, double until_s, const std::function<void(double)>& each,
           double bias0 = 0.0) {
  const double dt = 0.05;
  for (int k = 0; k * dt <= until_s; ++k) {
    const double t = k * dt;
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    const Eigen::Isometry3d pose = CirclePose(t, 4.0, 0.5);
    if (k % 2 == 0) {
      for (int j = 0; j < 2; ++j) {
        if (j == 0 && t >= 60.0 && t < 140.0) continue;
        BearingMeasurement b;
        b.t_ns = t_ns;
        b.ap_id = testing::ApName(j);
        b.azimuth_rad = WrapAngle(TrueAzimuth(pose, est->options().body_T_array, kAps[j]) +
                                  0.02 * std::sin(1.3 * k + j) + (j == 0 ? bias0 : 0.0));
        est->AddBearing(b);
      }
    }
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body = pose;
    est->AddOdometry(s);
    each(t);
  }
}

TEST(Dormancy, AnUnseenApLeavesThePriorIntoTheMapAndComesBackFromIt) {
  EstimatorOptions o;
  o.window_s = 10.0;
  o.ap_dormant_after_s = 30.0;
  Estimator est(o);
  uint32_t prior_dim_before = 0, prior_dim_dormant = 0;
  bool was_dormant = false, came_back = false;
  Eigen::Matrix3d map_cov = Eigen::Matrix3d::Zero();
  Drive(&est, 200.0, [&](double t) {
    const auto& aps = est.smoother().aps();
    if (aps.empty()) return;
    if (t > 55.0 && t < 60.0) prior_dim_before = est.Stats().prior_dimension;
    if (aps[0].state == ApState::kDormant) {
      was_dormant = true;
      prior_dim_dormant = est.Stats().prior_dimension;
      map_cov = aps[0].map_prior->second;
      EXPECT_EQ(est.smoother().prior().Find({BlockKind::kAp, 0}), -1);
      EXPECT_EQ(est.smoother().prior().Find({BlockKind::kBias, 0}), -1);
      EXPECT_TRUE(aps[0].fixed_rays.empty());
    }
    if (was_dormant && aps[0].state == ApState::kActive) came_back = true;
  });
  ASSERT_TRUE(was_dormant);
  ASSERT_TRUE(came_back);
  // The AP and its bias left the prior: its rank fell by their informative
  // directions (at most 3 + 1; z may carry none there, the height prior is a
  // separate factor).
  EXPECT_GE(prior_dim_before - prior_dim_dormant, 2u);
  EXPECT_LE(prior_dim_before - prior_dim_dormant, 4u);
  // The map entry is a real marginal: positive definite, not a pin.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(map_cov);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  EXPECT_LT(std::sqrt(es.eigenvalues()[1]), 0.5);
  const ApTrack& ap = est.smoother().aps()[0];
  EXPECT_TRUE(ap.map_prior.has_value());
  EXPECT_LT((Eigen::Vector2d(ap.x[0], ap.x[1]) - kAps[0].head<2>()).norm(), 0.3);
}

// A returning AP keeps what was known of its bias: its prior is the bias's
// marginal when it left (not the zero-mean default), so the first bearings
// after its return do not drag the bias — and with it the heading — around.
TEST(Dormancy, TheBiasMarginalGoesWithTheMapEntry) {
  EstimatorOptions o;
  o.window_s = 10.0;
  o.ap_dormant_after_s = 30.0;
  Estimator est(o);
  const double bias = 0.08;
  bool was_dormant = false;
  double prior_mean = 0.0, prior_sigma = 0.0, worst_after_return = 0.0;
  Drive(
      &est, 160.0,
      [&](double t) {
        const auto& aps = est.smoother().aps();
        if (aps.empty()) return;
        if (aps[0].state == ApState::kDormant) {
          was_dormant = true;
          prior_mean = aps[0].bias_prior_mean;
          prior_sigma = aps[0].bias_prior_sigma;
        }
        if (was_dormant && t >= 140.0) {
          worst_after_return = std::max(worst_after_return, std::abs(aps[0].bias - bias));
        }
      },
      bias);
  ASSERT_TRUE(was_dormant);
  EXPECT_NEAR(prior_mean, bias, 0.02);
  EXPECT_GT(prior_sigma, 0.0);
  EXPECT_LT(prior_sigma, 0.5 * o.ap_bias_sigma_rad);
  EXPECT_LT(worst_after_return, 0.03);
}

TEST(Dormancy, ALoadedMapIsUsedAsAPriorWhenTheApIsSeen) {
  EstimatorOptions o;
  Estimator est(o);
  ApEstimate e;
  e.ap_id = testing::ApName(0);
  e.position = kAps[0] + Eigen::Vector3d(0.1, -0.1, 0.0);
  e.covariance = Eigen::Matrix3d::Identity() * 0.01;
  est.LoadApMap({e});
  ASSERT_EQ(est.smoother().aps().at(0).state, ApState::kDormant);
  Drive(&est, 20.0, [](double) {});
  const ApTrack& ap = est.smoother().aps().at(0);
  EXPECT_EQ(ap.state, ApState::kActive);
  EXPECT_TRUE(ap.mature);  // a known AP is trusted at once (σ 0.1 m)
  EXPECT_LT((Eigen::Vector2d(ap.x[0], ap.x[1]) - kAps[0].head<2>()).norm(), 0.2);
}

}  // namespace
}  // namespace viwid::est
