// Fixed-pose rays take their pose uncertainty from the pose's marginal
// covariance when it left the window (fixed_ray_sigma.h), not a constant.
#include "viwid/estimator/fixed_ray_sigma.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fixtures.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {
namespace {

using testing::CirclePose;
using testing::Planar;
using testing::TrueAzimuth;

// Array at the origin looking along +x (identity mount), target 5 m ahead.
struct RayCase {
  std::unique_ptr<ceres::Manifold> manifold = MakePoseManifold();
  PoseBlock pose = ToPoseBlock(Planar(0.0, 0.0, 0.0));
  Eigen::Vector3d target{5.0, 0.0, 0.0};
  std::optional<double> Variance(const Matrix6d& cov, bool ambiguous = false) const {
    return FixedRayPoseVariance(*manifold, pose.data(), cov, Eigen::Isometry3d::Identity(), target,
                                ambiguous);
  }
};

TEST(FixedRaySigma, YawVarianceIsTheHeadingsAndPositionCountsAcrossTheRayOverRange) {
  RayCase c;
  // Tangent rotation is a half angle (pose.h): yaw σ 0.02 rad is δφ_z σ 0.01.
  Matrix6d yaw = Matrix6d::Zero();
  yaw(5, 5) = 0.01 * 0.01;
  EXPECT_NEAR(*c.Variance(yaw), 0.02 * 0.02, 1e-9);
  Matrix6d across = Matrix6d::Zero();
  across(1, 1) = 0.5 * 0.5;  // y: across a ray along x
  EXPECT_NEAR(*c.Variance(across), std::pow(0.5 / 5.0, 2), 1e-9);
  Matrix6d along = Matrix6d::Zero();
  along(0, 0) = 0.5 * 0.5;
  EXPECT_LT(*c.Variance(along), 1e-12);
  // A larger marginal gives a larger variance.
  EXPECT_GT(*c.Variance(4.0 * (yaw + across)), 3.9 * *c.Variance(yaw + across));
  // Correlation enters with its sign: a yaw error to the left (+δφ_z) moves
  // the predicted azimuth right, a position error to the left (+y) too.
  Matrix6d corr = yaw + across;
  corr(1, 5) = corr(5, 1) = 0.9 * 0.01 * 0.5;
  EXPECT_GT(*c.Variance(corr), *c.Variance(yaw + across));
}

// A linear array's ray is predicted as the cone angle atan2(p_y, √(p_x²+p_z²)):
// near end-fire, for an AP 2.5 m above the array, a position error along the
// array axis (y) moves it by √(p_x²+p_z²)/|p|² per metre, 4× the azimuth's
// p_x/(p_x²+p_y²) here; the height moves it too, the azimuth not at all.
TEST(FixedRaySigma, AmbiguousRayTakesTheConeAnglesSensitivity) {
  RayCase c;
  c.target = Eigen::Vector3d(0.5, 5.0, 2.5);
  const Eigen::Vector3d& p = c.target;
  Matrix6d along_axis = Matrix6d::Zero();
  along_axis(1, 1) = 0.1 * 0.1;
  const double cone_rate = std::hypot(p.x(), p.z()) / p.squaredNorm();
  const double azimuth_rate = p.x() / (p.x() * p.x() + p.y() * p.y());
  EXPECT_NEAR(*c.Variance(along_axis, true), std::pow(0.1 * cone_rate, 2), 1e-9);
  EXPECT_NEAR(*c.Variance(along_axis, false), std::pow(0.1 * azimuth_rate, 2), 1e-9);
  EXPECT_GT(*c.Variance(along_axis, true), 10.0 * *c.Variance(along_axis, false));
  Matrix6d height = Matrix6d::Zero();
  height(2, 2) = 0.1 * 0.1;
  EXPECT_GT(*c.Variance(height, true), 1e-6);
  EXPECT_LT(*c.Variance(height, false), 1e-12);
}

TEST(FixedRaySigma, UnusableInputsGiveNoVariance) {
  RayCase c;
  Matrix6d cov = Matrix6d::Identity() * 1e-4;
  EXPECT_TRUE(c.Variance(cov).has_value());
  Matrix6d nan = cov;
  nan(2, 3) = nan(3, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(c.Variance(nan).has_value());
  Matrix6d negative = cov;
  negative(5, 5) = -1e-2;
  EXPECT_FALSE(c.Variance(negative).has_value());
  Matrix6d asymmetric = cov;
  asymmetric(0, 5) = 1e-3;
  EXPECT_FALSE(c.Variance(asymmetric).has_value());
  c.target = Eigen::Vector3d(0.0, 0.0, 2.5);  // above the array: no azimuth
  EXPECT_FALSE(c.Variance(cov).has_value());
  EXPECT_NEAR(ConstantRayPoseVariance(0.15, 0.01, 3.0), 0.01 * 0.01 + 0.05 * 0.05, 1e-15);
}

// A 40 s drive on a circle, exact odometry, 10 s window, one AP (1° bearing
// noise) that matures only after some of its bearings became fixed rays.
// The odometry noise model decides how well the poses are known when they
// leave the window; returns the largest fixed-ray σ.
double LargestFixedRaySigma(double odom_sigma_per_m, bool from_marginal) {
  EstimatorOptions o;
  o.window_s = 10.0;
  o.odom_sigma_trans_per_m = odom_sigma_per_m;
  o.odom_sigma_rot_per_m = odom_sigma_per_m;
  // All six degrees of freedom as loose as the odometry model says: the
  // vertical model would pin tilt and height, whose part of the pose's
  // uncertainty this test measures too (the bound below was set without it).
  o.vertical = VerticalModel::kFree;
  EstimatorTuning tuning;
  tuning.fixed_ray_sigma_from_marginal = from_marginal;
  Smoother sm(o, tuning);
  const Eigen::Vector3d ap(2.0, -1.0, 2.5);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, M_PI / 180.0);
  double largest = 0.0;
  for (int k = 0; k <= 800; ++k) {
    const double t = 0.05 * k;
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    const Eigen::Isometry3d pose = CirclePose(t);
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body = pose;
    sm.AddOdometry(s, nullptr);
    if (k % 2 == 0) {
      BearingMeasurement b;
      b.t_ns = t_ns;
      b.ap_id = "ap";
      b.azimuth_rad = WrapAngle(TrueAzimuth(pose, o.body_T_array, ap) + noise(rng));
      b.rssi_dbm = -50;
      sm.AddBearing(b);
    }
    for (const ApTrack& a : sm.aps()) {
      for (const FixedRay& r : a.fixed_rays) largest = std::max(largest, r.sigma_rad);
    }
  }
  EXPECT_FALSE(sm.aps().empty());
  return largest;
}

TEST(FixedRaySigma, RaysFromPoorlyKnownPosesAreWeightedDown) {
  const EstimatorTuning t;
  // The constants' largest σ: bearing σ with the pose terms at a 1 m range.
  const double bearing = EstimatorOptions().bearing_sigma_rad;
  const double constant_max =
      std::sqrt(bearing * bearing + ConstantRayPoseVariance(t.fixed_ray_position_sigma_m,
                                                            t.fixed_ray_yaw_sigma_rad, 1.0));
  const double quiet = LargestFixedRaySigma(0.002, true);
  const double noisy = LargestFixedRaySigma(0.2, true);
  // Constants only: the odometry model makes no difference.
  const double noisy_constant = LargestFixedRaySigma(0.2, false);
  const double quiet_constant = LargestFixedRaySigma(0.002, false);
  // Not exactly equal: the AP estimate (hence the range) differs a little.
  EXPECT_NEAR(noisy_constant, quiet_constant, 1e-3);
  EXPECT_GT(quiet, bearing);
  EXPECT_LE(quiet, constant_max + 1e-9);  // well-known poses: the floor
  EXPECT_LE(noisy_constant, constant_max + 1e-9);
  // Poorly known poses: the pose term (σ² − bearing σ²) well above the
  // constants' largest.
  auto pose_var = [&](double s) { return s * s - bearing * bearing; };
  EXPECT_GT(pose_var(noisy), 1.5 * pose_var(constant_max))
      << "noisy " << noisy << " quiet " << quiet << " constants " << noisy_constant;
}

}  // namespace
}  // namespace viwid::est
