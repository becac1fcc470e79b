// The vertical model (EstimatorOptions::vertical, factors/vertical_factor.h):
// a ramp that the odometry reports is followed (z and pitch), a flat floor
// stays flat and level even with a biased AP, and the published correction
// map←odom has x, y and yaw only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "fixtures.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {
namespace {

using testing::TrueAzimuth;

const std::vector<Eigen::Vector3d> kAps = {{2.0, 3.0, 2.6}, {-3.0, -2.0, 2.8}, {1.0, -6.0, 2.5}};

// Circle of radius 4 m at 0.5 m/s; with `ramp`, z climbs 0.5 m between 20 s
// and 40 s and stays there, pitched along the slope while climbing.
Eigen::Isometry3d TruthPose(double t, bool ramp) {
  Eigen::Isometry3d T = testing::CirclePose(t, 4.0, 0.5);
  if (!ramp) return T;
  const double climb = 0.5 / 20.0;  // m/s while on the ramp
  const double z = climb * std::clamp(t - 20.0, 0.0, 20.0);
  const double pitch = (t > 20.0 && t < 40.0) ? -std::atan(climb / 0.5) : 0.0;
  T.linear() = T.linear() * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation().z() = z;
  return T;
}

// The odometry: the truth with a heading drift of 0.05°/s about the start
// (attitude relative to gravity stays exact, as a real VIO's does) and a
// height drift of z_drift m/s.
Eigen::Isometry3d OdometryPose(const Eigen::Isometry3d& truth, double t, double z_drift) {
  Eigen::Isometry3d o = Eigen::Isometry3d(Eigen::AngleAxisd(0.00087 * t, Eigen::Vector3d::UnitZ())) * truth;
  o.translation().z() += z_drift * t;
  return o;
}

double TiltDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double c = std::clamp(a.linear().col(2).dot(b.linear().col(2)), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

struct DriveResult {
  double max_z_error = 0.0, max_tilt_deg = 0.0, max_xy_error = 0.0;
  double z_at_end = 0.0;
};

struct Scenario {
  bool ramp = false;
  double z_drift = 0.0;  // of the odometry, m/s
  // A consistently biased stretch of one AP: index (-1: none), from, to, offset (rad).
  int biased_ap = -1;
  double bias_from_s = 0.0, bias_to_s = 0.0, offset = 0.0;
};

DriveResult Drive(Estimator* est, double until_s, const Scenario& sc,
                  const std::function<void(const PoseOutput&)>& each = nullptr) {
  DriveResult r;
  const double dt = 0.05;
  for (int k = 0; k * dt <= until_s; ++k) {
    const double t = k * dt;
    const int64_t t_ns = static_cast<int64_t>(std::llround((t + 100.0) * 1e9));
    const Eigen::Isometry3d truth = TruthPose(t, sc.ramp);
    if (k % 2 == 0) {
      for (int j = 0; j < static_cast<int>(kAps.size()); ++j) {
        BearingMeasurement b;
        b.t_ns = t_ns;
        b.ap_id = testing::ApName(j);
        double z = TrueAzimuth(truth, est->options().body_T_array, kAps[j]) +
                   0.03 * std::sin(1.3 * k + 2.0 * j);
        if (j == sc.biased_ap && t >= sc.bias_from_s && t < sc.bias_to_s) z += sc.offset;
        b.azimuth_rad = WrapAngle(z);
        b.rssi_dbm = -50.0;
        est->AddBearing(b);
      }
    }
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body = OdometryPose(truth, t, sc.z_drift);
    const PoseOutput out = est->AddOdometry(s);
    if (each) each(out);
    if (t < 5.0) continue;
    const Eigen::Vector3d d = out.map_T_body.translation() - truth.translation();
    r.max_z_error = std::max(r.max_z_error, std::abs(d.z()));
    r.max_xy_error = std::max(r.max_xy_error, d.head<2>().norm());
    r.max_tilt_deg = std::max(r.max_tilt_deg, TiltDeg(out.map_T_body, truth));
    r.z_at_end = out.map_T_body.translation().z();
  }
  return r;
}

std::vector<ApEstimate> TrueMap() {
  std::vector<ApEstimate> aps;
  for (size_t j = 0; j < kAps.size(); ++j) {
    ApEstimate a;
    a.ap_id = testing::ApName(static_cast<int>(j));
    a.position = kAps[j];
    a.covariance = Eigen::Matrix3d::Identity() * 0.01;
    a.state = ApState::kDormant;
    aps.push_back(a);
  }
  return aps;
}

// A ramp with the default (kGround) and kFollowOdometry: z and pitch follow
// the odometry, the heading drift is corrected, and the correction has no
// roll or pitch (nor z, following the odometry).
TEST(Vertical, ARampInTheOdometryIsFollowedNotFlattened) {
  for (VerticalModel model : {VerticalModel::kGround, VerticalModel::kFollowOdometry}) {
    SCOPED_TRACE(static_cast<int>(model));
    EstimatorOptions o;
    o.pose_covariance = false;
    if (model == VerticalModel::kGround) {
      ASSERT_EQ(o.vertical, model);  // the default
    }
    o.vertical = model;
    Estimator est(o);
    est.LoadApMap(TrueMap());
    double max_correction_tilt = 0.0, max_correction_z = 0.0;
    Scenario sc;
    sc.ramp = true;
    const DriveResult r = Drive(&est, 60.0, sc, [&](const PoseOutput& p) {
      max_correction_tilt =
          std::max(max_correction_tilt, TiltDeg(p.map_T_odom, Eigen::Isometry3d::Identity()));
      max_correction_z = std::max(max_correction_z, std::abs(p.map_T_odom.translation().z()));
    });
    EXPECT_NEAR(r.z_at_end, 0.5, 0.02);  // climbed with the odometry
    EXPECT_LT(r.max_z_error, 0.02);
    EXPECT_LT(r.max_tilt_deg, 0.1);      // pitched while climbing, level after
    EXPECT_LT(r.max_xy_error, 0.3);      // the heading drift is corrected meanwhile
    EXPECT_LT(max_correction_tilt, 1e-9);
    if (model == VerticalModel::kFollowOdometry) {
      EXPECT_LT(max_correction_z, 1e-12);
    }
  }
}

// On a flat floor the odometry's height drift (here 1 cm/s) is not motion:
// kGround keeps the height, kFollowOdometry publishes the drift.
TEST(Vertical, GroundKeepsTheHeightWhereTheOdometrysDrifts) {
  Scenario sc;
  sc.z_drift = 0.01;
  EstimatorOptions o;
  o.pose_covariance = false;
  Estimator ground(o);
  ground.LoadApMap(TrueMap());
  const DriveResult g = Drive(&ground, 60.0, sc);
  EXPECT_LT(g.max_z_error, 0.03);
  EXPECT_LT(g.max_tilt_deg, 0.1);
  o.vertical = VerticalModel::kFollowOdometry;
  Estimator follow(o);
  follow.LoadApMap(TrueMap());
  const DriveResult f = Drive(&follow, 60.0, sc);
  EXPECT_NEAR(f.z_at_end, 0.6, 0.02);
}

TEST(Vertical, ABiasedApDoesNotTiltOrLiftAFlatFloorPose) {
  // Unknown APs (triangulated), one of them 0.4 rad off for 40 s.
  EstimatorOptions o;
  o.pose_covariance = false;
  Estimator est(o);
  Scenario sc;
  sc.biased_ap = 0;
  sc.bias_from_s = 70.0;
  sc.bias_to_s = 110.0;
  sc.offset = 0.4;
  const DriveResult r = Drive(&est, 150.0, sc);
  EXPECT_LT(r.max_z_error, 0.02);
  EXPECT_LT(r.max_tilt_deg, 0.2);
}

TEST(Vertical, GravityOnlyHoldsTiltAndLeavesTheHeightToTheOdometryChain) {
  EstimatorOptions o;
  o.pose_covariance = false;
  o.vertical = VerticalModel::kGravityOnly;
  Estimator est(o);
  est.LoadApMap(TrueMap());
  Scenario sc;
  sc.ramp = true;
  const DriveResult r = Drive(&est, 60.0, sc);
  EXPECT_LT(r.max_tilt_deg, 0.1);
  EXPECT_NEAR(r.z_at_end, 0.5, 0.05);  // exact relative odometry: z still follows it
}

}  // namespace
}  // namespace viwid::est
