// `viwid eval` against values computed by hand on tiny trajectories.
#include "viwid/tool/eval.h"

#include <gtest/gtest.h>

#include <cmath>

#include "viwid/tool/errors.h"
#include "viwid/tool/eval_report.h"

namespace viwid::tool {
namespace {

constexpr int64_t kSec = 1000000000;

StampedPose At(int64_t t_s, Eigen::Vector3d p, double yaw_deg = 0) {
  StampedPose s;
  s.t_ns = t_s * kSec;
  s.pose.translation() = p;
  s.pose.linear() =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return s;
}

// Ground truth: 5 poses 1 m apart along x, facing +x.
Trajectory Line() {
  Trajectory gt;
  for (int i = 0; i < 5; ++i) gt.push_back(At(i, {double(i), 0, 0}));
  return gt;
}

TEST(Eval, PercentileIsNumpysLinearInterpolation) {
  const std::vector<double> v = {0.0, 0.1, 0.2, 0.3, 0.4};
  EXPECT_NEAR(Percentile(v, 50), 0.2, 1e-12);
  EXPECT_NEAR(Percentile(v, 90), 0.36, 1e-12);   // 0.9 * 4 = 3.6 -> 0.3 + 0.6 * 0.1
  EXPECT_NEAR(Percentile(v, 99), 0.396, 1e-12);  // 3.96 -> 0.3 + 0.96 * 0.1
  EXPECT_NEAR(Percentile({7.0}, 90), 7.0, 1e-12);
}

TEST(Eval, UnalignedErrorsMatchHandValues) {
  Trajectory est;
  // y offsets 0, 0.1, ... 0.4 m and yaw errors 0, 1, ... 4 degrees.
  for (int i = 0; i < 5; ++i) est.push_back(At(i, {double(i), 0.1 * i, 0}, i));
  const TrajectoryResult r = EvaluateTrajectory(Line(), est);
  EXPECT_EQ(r.matched, 5u);
  EXPECT_NEAR(r.gt_length_m, 4.0, 1e-12);
  EXPECT_NEAR(r.unaligned.trans.median, 0.2, 1e-9);
  EXPECT_NEAR(r.unaligned.trans.p90, 0.36, 1e-9);
  EXPECT_NEAR(r.unaligned.trans.p99, 0.396, 1e-9);
  EXPECT_NEAR(r.unaligned.trans.mean, 0.2, 1e-9);
  EXPECT_NEAR(r.unaligned.trans.rmse, std::sqrt(0.06), 1e-9);
  EXPECT_NEAR(r.unaligned.trans_xy.median, 0.2, 1e-9);
  EXPECT_NEAR(r.unaligned.rot_deg.median, 2.0, 1e-9);
  EXPECT_NEAR(r.unaligned.rot_deg.p90, 3.6, 1e-9);
  EXPECT_NEAR(r.unaligned.rot_deg.max, 4.0, 1e-9);
}

TEST(Eval, InterpolatesGroundTruthBetweenSamples) {
  Trajectory est = {At(0, {0, 0, 0}), At(1, {1, 0, 0}), At(2, {2, 0, 0})};
  est[1].t_ns = kSec / 2;  // halfway between gt 0 and 1: gt (0.5, 0, 0), error 0.5 m
  EvalOptions o;
  o.max_gap_s = 1.5;  // the ground truth is 1 s apart
  const TrajectoryResult r = EvaluateTrajectory(Line(), est, o);
  EXPECT_EQ(r.matched, 3u);
  EXPECT_NEAR(r.unaligned.errors.trans_m[1], 0.5, 1e-12);
  // Outside the ground truth's span: not matched.
  est.push_back(At(9, {9, 0, 0}));
  EXPECT_EQ(EvaluateTrajectory(Line(), est, o).matched, 3u);
  // A ground-truth gap wider than max_gap_s is not interpolated across.
  o.max_gap_s = 0.5;
  EXPECT_THROW(EvaluateTrajectory(Line(), est, o), InputError);
}

TEST(Eval, Se3AlignmentRecoversAKnownRotationAndTranslation) {
  // A non-planar ground truth (helix) so the 3D alignment is unique.
  Trajectory gt;
  for (int i = 0; i < 40; ++i) {
    const double a = 0.3 * i;
    gt.push_back(At(i, {3 * std::cos(a), 3 * std::sin(a), 0.1 * i}, a * 180 / M_PI));
  }
  Eigen::Isometry3d known = Eigen::Isometry3d::Identity();
  known.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
  known.translation() = Eigen::Vector3d(5, -2, 1);
  // The estimate lives in a frame `known` away: gt = known * est.
  Trajectory est = gt;
  for (StampedPose& p : est) p.pose = known.inverse() * p.pose;
  const TrajectoryResult r = EvaluateTrajectory(gt, est);
  EXPECT_LT((r.se3.alignment.matrix() - known.matrix()).norm(), 1e-9);
  EXPECT_LT(r.se3.trans.max, 1e-9);
  EXPECT_LT(r.se3.rot_deg.max, 1e-6);
  EXPECT_GT(r.unaligned.trans.median, 1.0);  // unaligned sees the offset
  // Relative errors ignore any global transform.
  EXPECT_LT(r.rpe_trans_m.max, 1e-9);
}

TEST(Eval, Se2AlignmentRecoversYawAndXyTranslation) {
  Trajectory gt;
  for (int i = 0; i < 20; ++i)
    gt.push_back(At(i, {std::cos(0.4 * i) * 4, 2.0 * std::sin(0.3 * i), 0}));
  Eigen::Isometry3d known = Eigen::Isometry3d::Identity();
  known.linear() = Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  known.translation() = Eigen::Vector3d(1.5, 0.25, 0);
  Trajectory est = gt;
  for (StampedPose& p : est) p.pose = known.inverse() * p.pose;
  const TrajectoryResult r = EvaluateTrajectory(gt, est);
  EXPECT_LT((r.se2.alignment.matrix() - known.matrix()).norm(), 1e-9);
  EXPECT_LT(r.se2.trans_xy.max, 1e-9);
  EXPECT_LT(r.se2.rot_deg.max, 1e-6);
}

TEST(Eval, TranslationOffsetUnalignedIsItsNorm) {
  Trajectory est = Line();
  for (StampedPose& p : est) p.pose.translation() += Eigen::Vector3d(0.3, 0.4, 1.2);
  const TrajectoryResult r = EvaluateTrajectory(Line(), est);
  EXPECT_NEAR(r.unaligned.trans.median, 1.3, 1e-12);
  EXPECT_NEAR(r.unaligned.trans_xy.p99, 0.5, 1e-12);
  EXPECT_LT(r.se3.trans.max, 1e-9);
}

TEST(Eval, RelativePoseErrorOfAScaleDrift) {
  // The estimate travels 1.1 m per 1 m of truth: 0.1 m relative error per second.
  Trajectory est;
  for (int i = 0; i < 5; ++i) est.push_back(At(i, {1.1 * i, 0, 0}));
  const TrajectoryResult r = EvaluateTrajectory(Line(), est);
  EXPECT_EQ(r.rpe_trans_m.n, 4u);
  EXPECT_NEAR(r.rpe_trans_m.median, 0.1, 1e-12);
  EXPECT_NEAR(r.rpe_rot_deg.max, 0.0, 1e-9);
}

TEST(Eval, TooFewMatchesIsAnError) {
  EXPECT_THROW(EvaluateTrajectory(Line(), {At(100, {0, 0, 0})}), InputError);
}

TEST(Eval, ApErrorsByIdIncludingMissingAndExtra) {
  const std::vector<ApPosition> truth = {{"a", {1, 2, 3}}, {"b", {4, 5, 2.5}}, {"c", {0, 0, 3}}};
  const std::vector<ApPosition> est = {{"b", {4.3, 5.4, 2.5}}, {"a", {1, 2, 2}}, {"zz", {9, 9, 9}}};
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation() = Eigen::Vector3d(0, 0, 1);
  const ApResult r = EvaluateAps(truth, est, shift);
  ASSERT_EQ(r.aps.size(), 3u);
  EXPECT_NEAR(r.aps[0].error_m, 1.0, 1e-12);
  EXPECT_NEAR(r.aps[0].error_xy_m, 0.0, 1e-12);
  EXPECT_NEAR(r.aps[0].error_se3_m, 0.0, 1e-12);  // the shift moves it onto the truth
  EXPECT_NEAR(r.aps[1].error_m, 0.5, 1e-12);
  EXPECT_FALSE(r.aps[2].estimated);
  EXPECT_EQ(r.extra_estimated, 1u);
  EXPECT_EQ(r.error_m.n, 2u);
  EXPECT_NEAR(r.error_m.median, 0.75, 1e-12);
}

TEST(Eval, ReportCarriesTheOdometryBaselineColumn) {
  Trajectory est, odo;
  for (int i = 0; i < 5; ++i) {
    est.push_back(At(i, {double(i), 0.01 * i, 0}));  // errors 0 .. 0.04
    odo.push_back(At(i, {double(i), 0.5 * i, 0}));   // errors 0 .. 2.0
  }
  EvalReport rep;
  rep.estimate = EvaluateTrajectory(Line(), est);
  rep.odometry = EvaluateTrajectory(Line(), odo);
  EXPECT_NEAR(rep.odometry->unaligned.trans_xy.median, 1.0, 1e-12);
  EXPECT_NEAR(rep.odometry->unaligned.trans_xy.p90, 1.8, 1e-12);
  const std::string table = FormatEvalTable(rep);
  // Row "XY error, unaligned median [m]": viwid 0.020, odometry 1.000.
  const size_t row = table.find("XY error, unaligned median [m]");
  ASSERT_NE(row, std::string::npos);
  const std::string line = table.substr(row, table.find('\n', row) - row);
  EXPECT_NE(line.find("0.020"), std::string::npos) << line;
  EXPECT_NE(line.find("1.000"), std::string::npos) << line;
  EXPECT_NE(table.find("odometry"), std::string::npos);
  const std::string json = FormatEvalJson(rep);
  EXPECT_NE(json.find("\"odometry\":{"), std::string::npos);
  EXPECT_NE(json.find("\"median\":1,"), std::string::npos);
}

}  // namespace
}  // namespace viwid::tool
