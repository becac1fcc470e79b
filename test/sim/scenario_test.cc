// Simulate(): determinism, frames and timestamps, bearings consistent with
// the geometry, independence of the component streams, input validation.
#include "viwid/sim/scenario.h"

#include <gtest/gtest.h>

#include <cmath>

namespace viwid::sim {
namespace {

ScenarioConfig Short(OdometryKind kind, uint64_t seed, double duration = 240.0) {
  return OfficeScenario(kind, duration, seed);
}

TEST(ScenarioTest, DeterministicForASeed) {
  const SimulatedRun a = Simulate(Short(OdometryKind::kWheelLike, 11));
  const SimulatedRun b = Simulate(Short(OdometryKind::kWheelLike, 11));
  ASSERT_EQ(a.truth.size(), b.truth.size());
  ASSERT_EQ(a.bearings.size(), b.bearings.size());
  for (size_t i = 0; i < a.truth.size(); ++i) {
    ASSERT_EQ(a.truth[i].world_T_body.matrix(), b.truth[i].world_T_body.matrix());
    ASSERT_EQ(a.odometry[i].odom_T_body.matrix(), b.odometry[i].odom_T_body.matrix());
  }
  for (size_t i = 0; i < a.bearings.size(); ++i) {
    ASSERT_EQ(a.bearings[i].t_ns, b.bearings[i].t_ns);
    ASSERT_EQ(a.bearings[i].azimuth_rad, b.bearings[i].azimuth_rad);
    ASSERT_EQ(a.bearings[i].rssi_dbm, b.bearings[i].rssi_dbm);
  }
  const SimulatedRun c = Simulate(Short(OdometryKind::kWheelLike, 12));
  EXPECT_NE(a.bearings.size(), c.bearings.size());
}

TEST(ScenarioTest, OdometryKindDoesNotChangePathOrBearings) {
  const SimulatedRun vio = Simulate(Short(OdometryKind::kVioLike, 4));
  const SimulatedRun wheel = Simulate(Short(OdometryKind::kWheelLike, 4));
  ASSERT_EQ(vio.truth.size(), wheel.truth.size());
  ASSERT_EQ(vio.bearings.size(), wheel.bearings.size());
  for (size_t i = 0; i < vio.truth.size(); i += 97) {
    EXPECT_EQ(vio.truth[i].world_T_body.matrix(), wheel.truth[i].world_T_body.matrix());
  }
  for (size_t i = 0; i < vio.bearings.size(); i += 97) {
    EXPECT_EQ(vio.bearings[i].azimuth_rad, wheel.bearings[i].azimuth_rad);
  }
}

TEST(ScenarioTest, LinearArrayReportsTheConeAngle) {
  // A linear array measures cos(elevation)·sin(azimuth): its reference is
  // the cone angle, nearer broadside than the folded azimuth for the APs on
  // the ceiling, and the error is against it.
  EXPECT_NEAR(ConeAngleInArray(Eigen::Isometry3d::Identity(), Eigen::Vector3d(2.0, 2.0 * std::sqrt(3.0), 2.5)) *
                  180.0 / M_PI,
              47.26, 0.01);
  ScenarioConfig c = Short(OdometryKind::kVioLike, 2);
  c.SetArray(ArrayKind::kLinear);
  const SimulatedRun run = Simulate(c);
  size_t compressed = 0;
  for (const SimulatedBearing& b : run.bearings) {
    const Eigen::Isometry3d world_T_array = run.trajectory.PoseAt(b.t_ns) * c.array.body_T_array;
    const Eigen::Vector3d p =
        world_T_array.inverse() * run.aps[static_cast<size_t>(b.ap_index)].position;
    const double cos_elevation = std::hypot(p.x(), p.y()) / p.norm();
    ASSERT_NEAR(std::sin(b.reference_rad), cos_elevation * std::sin(b.true_azimuth_rad), 1e-9);
    ASSERT_NEAR(WrapAngle(b.azimuth_rad - b.reference_rad - b.error_rad), 0.0, 1e-9);
    compressed += std::abs(FoldFront(b.true_azimuth_rad)) - std::abs(b.reference_rad) > 5.0 * M_PI / 180.0;
  }
  EXPECT_GT(compressed, run.bearings.size() / 50);
}

TEST(ScenarioTest, ArrayKindChangesOnlyTheLinearArraysOwnErrors) {
  // Square vs linear on one seed is a paired comparison: the linear array's
  // extra draws (end-fire AR(1), mirror runs) come from their own stream, so
  // away from end-fire (no extra error, no mirror, no fold) both report the
  // same error — bias, AR(1) core and bad stretches are the same draws.
  ScenarioConfig c = Short(OdometryKind::kVioLike, 1);
  const SimulatedRun square = Simulate(c);
  c.SetArray(ArrayKind::kLinear);
  const SimulatedRun linear = Simulate(c);
  ASSERT_EQ(square.bearings.size(), linear.bearings.size());
  size_t compared = 0;
  for (size_t i = 0; i < square.bearings.size(); ++i) {
    const SimulatedBearing& s = square.bearings[i];
    const SimulatedBearing& l = linear.bearings[i];
    ASSERT_EQ(s.t_ns, l.t_ns);
    const double folded = FoldFront(l.true_azimuth_rad);
    if (std::abs(folded) > 60.0 * M_PI / 180.0 || std::abs(folded + s.error_rad) >= M_PI / 2)
      continue;
    ++compared;
    ASSERT_NEAR(l.error_rad, s.error_rad, 1e-12) << "bearing " << i;
  }
  EXPECT_GT(compared, square.bearings.size() / 3);
}

TEST(ScenarioTest, FramesTimestampsAndRates) {
  ScenarioConfig c = Short(OdometryKind::kVioLike, 2);
  c.odometry.rate_hz = 100.0;
  const SimulatedRun run = Simulate(c);
  ASSERT_EQ(run.truth.size(), run.odometry.size());
  EXPECT_EQ(run.truth.size(), 240u * 100u + 1u);
  EXPECT_EQ(run.truth.front().t_ns, c.start_time_ns);
  // The odometry frame coincides with the world at the first pose.
  EXPECT_TRUE(run.odometry.front().odom_T_body.isApprox(run.truth.front().world_T_body, 1e-12));
  EXPECT_FALSE(run.odometry.front().increment_covariance.has_value());
  for (size_t i = 1; i < run.truth.size(); ++i) {
    ASSERT_EQ(run.truth[i].t_ns - run.truth[i - 1].t_ns, 10'000'000);
    ASSERT_EQ(run.odometry[i].t_ns, run.truth[i].t_ns);
    ASSERT_TRUE(run.odometry[i].increment_covariance.has_value());
  }
  // Bearings are time-sorted, inside the run, from known APs with MAC-like ids.
  ASSERT_FALSE(run.bearings.empty());
  for (size_t i = 0; i < run.bearings.size(); ++i) {
    const SimulatedBearing& b = run.bearings[i];
    if (i > 0) {
      ASSERT_GE(b.t_ns, run.bearings[i - 1].t_ns);
    }
    ASSERT_GE(b.t_ns, run.truth.front().t_ns);
    ASSERT_LE(b.t_ns, run.truth.back().t_ns);
    ASSERT_EQ(b.ap_id, run.aps[static_cast<size_t>(b.ap_index)].id);
    ASSERT_GT(b.azimuth_rad, -M_PI);
    ASSERT_LE(b.azimuth_rad, M_PI);
    ASSERT_GE(b.rssi_dbm, c.rssi.min_report_dbm);
  }
  EXPECT_EQ(run.aps[0].id, "02:00:00:00:00:01");
}

TEST(ScenarioTest, BearingsAreTrueAzimuthPlusError) {
  ScenarioConfig c = Short(OdometryKind::kVioLike, 3);
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  mount.translation() = Eigen::Vector3d(0.1, -0.05, 0.45);
  c.array.body_T_array = mount;
  const SimulatedRun run = Simulate(c);
  for (size_t i = 0; i < run.bearings.size(); i += 13) {
    const SimulatedBearing& b = run.bearings[i];
    const Eigen::Isometry3d world_T_array = run.trajectory.PoseAt(b.t_ns) * mount;
    const double truth =
        AzimuthInArray(world_T_array, run.aps[static_cast<size_t>(b.ap_index)].position);
    ASSERT_NEAR(WrapAngle(b.true_azimuth_rad - truth), 0.0, 1e-9);
    ASSERT_NEAR(WrapAngle(b.azimuth_rad - b.true_azimuth_rad - b.error_rad), 0.0, 1e-9);
    ASSERT_FALSE(b.front_back_ambiguous);
  }
}

TEST(ScenarioTest, PerfectOdometryEqualsTruth) {
  const SimulatedRun run = Simulate(Short(OdometryKind::kPerfect, 1, 60));
  for (size_t i = 0; i < run.truth.size(); ++i) {
    ASSERT_TRUE(run.odometry[i].odom_T_body.isApprox(run.truth[i].world_T_body, 1e-9));
  }
}

TEST(ScenarioTest, GeneratedApLayout) {
  ScenarioConfig c = Short(OdometryKind::kVioLike, 1, 30);
  c.aps.clear();
  c.num_aps = 6;
  const SimulatedRun run = Simulate(c);
  ASSERT_EQ(run.aps.size(), 6u);
  for (const SimulatedAp& ap : run.aps) {
    EXPECT_GE(ap.position.z(), c.ap_height_min_m);
    EXPECT_LE(ap.position.z(), c.ap_height_max_m);
    EXPECT_TRUE(run.floor.Contains(ap.position.head<2>(), 0.4));
  }
  EXPECT_EQ(run.aps[5].id, "02:00:00:00:00:06");
}

TEST(ScenarioTest, RejectsBadConfiguration) {
  ScenarioConfig c = Short(OdometryKind::kVioLike, 1);
  c.duration_s = 0;
  EXPECT_THROW(Simulate(c), std::invalid_argument);
  c = Short(OdometryKind::kVioLike, 1);
  c.odometry.rate_hz = -1;
  EXPECT_THROW(Simulate(c), std::invalid_argument);
  c = Short(OdometryKind::kVioLike, 1);
  c.aps.push_back(c.aps.front());
  EXPECT_THROW(Simulate(c), std::invalid_argument);
  c = Short(OdometryKind::kVioLike, 1);
  c.bearing.update_rate_max_hz = 1.0;
  EXPECT_THROW(Simulate(c), std::invalid_argument);
  c = Short(OdometryKind::kVioLike, 1);
  c.aps[0].position.x() = std::nan("");
  EXPECT_THROW(Simulate(c), std::invalid_argument);
}

}  // namespace
}  // namespace viwid::sim
