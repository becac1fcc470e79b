// End-to-end smoke test on a tiny deterministic fixture: a circle with four
// APs, odometry with a yaw drift, near-exact bearings.
#include <gtest/gtest.h>

#include "fixtures.h"
#include "viwid/estimator/smoother.h"
#include "viwid/estimator/tuning.h"

namespace viwid::est {
namespace {

using testing::ApName;
using testing::CirclePose;
using testing::TrueAzimuth;

TEST(EstimatorSmoke, CircleWithDriftingOdometryIsCorrected) {
  EstimatorOptions o;
  o.window_s = 10.0;
  o.odom_sigma_rot_per_m = 0.01;
  Estimator est(o);
  const std::vector<Eigen::Vector3d> aps = {{3, 3, 2.5}, {-3, 2, 2.5}, {2, -6, 2.5}, {-4, -5, 2.5}};
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.03);
  const double dt = 0.05;
  const double drift = 0.003;  // rad/s of yaw drift
  double max_err_late = 0.0;
  double max_odo_err_late = 0.0;
  for (int k = 0; k <= 2400; ++k) {
    const double t = k * dt;
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    const Eigen::Isometry3d truth = CirclePose(t);
    const Eigen::Isometry3d odo =
        Eigen::Isometry3d(Eigen::AngleAxisd(drift * t, Eigen::Vector3d::UnitZ())) * truth;
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body = odo;
    const PoseOutput out = est.AddOdometry(s);
    if (k % 2 == 0) {
      for (int j = 0; j < 4; ++j) {
        BearingMeasurement b;
        b.t_ns = t_ns;
        b.ap_id = ApName(j);
        b.azimuth_rad = WrapAngle(TrueAzimuth(truth, o.body_T_array, aps[j]) + noise(rng));
        b.rssi_dbm = -50;
        est.AddBearing(b);
      }
    }
    if (t > 60.0) {
      max_err_late = std::max(max_err_late, (out.map_T_body.translation() - truth.translation()).norm());
      max_odo_err_late = std::max(max_odo_err_late, (odo.translation() - truth.translation()).norm());
    }
  }
  const EstimatorStats st = est.Stats();
  EXPECT_GT(st.solves, 100u);
  EXPECT_EQ(st.solve_failures, 0u);
  EXPECT_EQ(st.num_aps_active, 4u);
  EXPECT_GT(st.keyframes_marginalized, 50u);
  EXPECT_LT(max_err_late, 0.5 * max_odo_err_late);
  for (const ApEstimate& e : est.ApMap()) {
    const int j = e.ap_id.back() - '0';
    EXPECT_LT((e.position - aps[j]).head<2>().norm(), 0.6) << e.ap_id;
  }
  std::printf("late max error %.3f m (odometry %.3f m), prior dim %u, solve %.2f ms\n", max_err_late,
              max_odo_err_late, st.prior_dimension, st.last_solve_ms);
}

}  // namespace
}  // namespace viwid::est
