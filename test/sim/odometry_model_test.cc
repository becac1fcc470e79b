// Odometry drift: the documented error ranges on the office preset, the
// systematic parts (scale, wheel base) and honest increment covariances.
#include "viwid/sim/odometry_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "viwid/sim/scenario.h"
#include "viwid/sim/stats.h"

namespace viwid::sim {
namespace {

// Truth of a straight drive along x at 0.3 m/s, or a turn in place.
std::vector<TruthPose> Line(int n, double dt, double v, double yaw_rate) {
  std::vector<TruthPose> t;
  double x = 0, yaw = 0;
  for (int k = 0; k < n; ++k) {
    TruthPose p;
    p.t_ns = static_cast<int64_t>(std::llround(k * dt * 1e9));
    p.world_T_body.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.world_T_body.translation() = Eigen::Vector3d(x, 0, 0);
    t.push_back(p);
    x += v * dt;
    yaw += yaw_rate * dt;
  }
  return t;
}

double Yaw(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

TEST(OdometryModelTest, WheelScaleAndWheelBaseAreSystematic) {
  OdometrySpec spec;
  spec.kind = OdometryKind::kWheelLike;
  spec.wheel = WheelOdometrySpec{};
  spec.wheel.scale_error = 0.02;
  spec.wheel.wheelbase_error = 0.01;
  const auto straight = SimulateOdometry(Line(2001, 0.05, 0.3, 0.0), spec, 1);  // 30 m
  EXPECT_NEAR(straight.back().odom_T_body.translation().x(), 30.0 * 1.02, 1e-6);
  const auto spin = SimulateOdometry(Line(2001, 0.05, 0.0, 0.5), spec, 1);  // 50 rad
  const double turned = 50.0 * 1.01;
  EXPECT_NEAR(std::remainder(Yaw(spin.back().odom_T_body) - turned, 2 * M_PI), 0.0, 1e-6);
}

TEST(OdometryModelTest, VioHeadingRandomWalkMatchesItsSigma) {
  OdometrySpec spec;
  spec.kind = OdometryKind::kVioLike;
  spec.vio = VioOdometrySpec{};
  spec.vio.yaw_random_walk_rad_per_sqrt_s = 0.01;
  // Heading error after 100 s over many independent runs: σ = 0.01·√100 = 0.1.
  const auto truth = Line(2001, 0.05, 0.3, 0.0);
  double sum2 = 0;
  const int runs = 200;
  for (int r = 0; r < runs; ++r) {
    const auto odo = SimulateOdometry(truth, spec, static_cast<uint64_t>(r + 1));
    const double e = Yaw(odo.back().odom_T_body);
    sum2 += e * e;
  }
  EXPECT_NEAR(std::sqrt(sum2 / runs), 0.1, 0.015);
}

// Covariances are honest: over 1 s windows the squared yaw and forward
// errors average to no more than the summed covariance (not overconfident)
// and not absurdly less (not uselessly wide).
void CheckHonest(OdometryKind kind) {
  ScenarioConfig c = OfficeScenario(kind, 600.0, 9);
  const SimulatedRun run = Simulate(c);
  const size_t w = 20;  // 1 s at 20 Hz
  double yaw_err2 = 0, yaw_var = 0, x_err2 = 0, x_var = 0;
  for (size_t k = 0; k + w < run.truth.size(); k += w) {
    const Eigen::Isometry3d dt =
        run.truth[k].world_T_body.inverse() * run.truth[k + w].world_T_body;
    const Eigen::Isometry3d dodo =
        run.odometry[k].odom_T_body.inverse() * run.odometry[k + w].odom_T_body;
    const Eigen::Isometry3d err = dt.inverse() * dodo;
    yaw_err2 += std::pow(Yaw(err), 2);
    x_err2 += std::pow((dodo.translation() - dt.translation()).x(), 2);
    for (size_t j = k + 1; j <= k + w; ++j) {
      const Matrix6d& cov = *run.odometry[j].increment_covariance;
      yaw_var += cov(5, 5);
      x_var += cov(0, 0);
    }
  }
  EXPECT_LE(yaw_err2, 1.2 * yaw_var) << ToString(kind);
  EXPECT_GE(yaw_err2, 0.02 * yaw_var) << ToString(kind);
  EXPECT_LE(x_err2, 1.2 * x_var) << ToString(kind);
  EXPECT_GE(x_err2, 0.02 * x_var) << ToString(kind);
}

TEST(OdometryModelTest, CovarianceIsHonestVio) { CheckHonest(OdometryKind::kVioLike); }
TEST(OdometryModelTest, CovarianceIsHonestWheel) { CheckHonest(OdometryKind::kWheelLike); }

TEST(OdometryModelTest, OfficeDriftInDocumentedRanges) {
  // docs/simulator.md: VIO-like ~0.7 m median (unaligned) over 23 min (median
  // over seeds; single runs 0.4–1.1 m); wheel-like a few metres.
  std::vector<double> vio, wheel;
  auto median_error = [](OdometryKind kind, uint64_t seed) {
    ScenarioConfig c = OfficeScenario(kind, 1380.0, seed);
    c.aps.clear();  // odometry only: no bearings to simulate
    c.num_aps = 0;
    return ComputeOdometryStats(Simulate(c)).median_m;
  };
  for (uint64_t seed : {1, 2, 3, 4, 5}) {
    vio.push_back(median_error(OdometryKind::kVioLike, seed));
    wheel.push_back(median_error(OdometryKind::kWheelLike, seed));
  }
  const double vio_median = Percentile(vio, 50), wheel_median = Percentile(wheel, 50);
  EXPECT_GE(vio_median, 0.45);
  EXPECT_LE(vio_median, 1.0);
  for (double v : vio) {
    EXPECT_GE(v, 0.2);
    EXPECT_LE(v, 2.0);
  }
  EXPECT_GE(wheel_median, 1.2);
  EXPECT_LE(wheel_median, 5.0);
  EXPECT_GT(wheel_median, 1.5 * vio_median);
}

TEST(OdometryModelTest, VioRollAndPitchDoNotDrift) {
  const SimulatedRun run = Simulate(OfficeScenario(OdometryKind::kVioLike, 300.0, 2));
  const Eigen::Vector3d z = run.odometry.back().odom_T_body.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(z.z(), 1.0, 1e-9);
}

}  // namespace
}  // namespace viwid::sim
