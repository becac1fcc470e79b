#include "validation_score.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

#include "viwid/estimator/pose.h"
#include "viwid/estimator/pose_covariance.h"

namespace viwid::est::bench {
namespace {

double RadToDeg(double a) { return a * 180.0 / M_PI; }

}  // namespace

RunScore ScoreTrajectory(const tool::Trajectory& groundtruth, const tool::Trajectory& estimate) {
  RunScore s;
  std::vector<double> yaw, tilt, z;
  for (const tool::StampedPose& e : estimate) {
    Eigen::Isometry3d gt;
    if (!tool::InterpolatePose(groundtruth, e.t_ns, 0.5, &gt)) continue;
    const Eigen::Vector3d d = e.pose.translation() - gt.translation();
    s.t_ns.push_back(e.t_ns);
    s.xy_err.push_back(d.head<2>().norm());
    z.push_back(std::abs(d.z()));
    const Eigen::Vector3d up_e = e.pose.linear().col(2), up_g = gt.linear().col(2);
    tilt.push_back(RadToDeg(std::acos(std::clamp(up_e.dot(up_g), -1.0, 1.0))));
    yaw.push_back(
        std::abs(RadToDeg(std::remainder(est::Yaw(e.pose.linear()) - est::Yaw(gt.linear()), 2.0 * M_PI))));
  }
  if (s.xy_err.size() < 3) return s;
  const tool::Stats xy = tool::Summarize(s.xy_err);
  s.xy_median = xy.median;
  s.xy_p90 = xy.p90;
  s.xy_max = xy.max;
  s.yaw_median_deg = tool::Summarize(yaw).median;
  s.tilt_p90_deg = tool::Summarize(tilt).p90;
  s.z_p90_m = tool::Summarize(z).p90;
  const tool::TrajectoryResult r = tool::EvaluateTrajectory(groundtruth, estimate);
  s.se2_median = r.se2.trans_xy.median;
  s.se2_p90 = r.se2.trans_xy.p90;
  return s;
}

ConsistencyScore ScoreConsistency(const tool::Trajectory& groundtruth,
                                  const std::vector<PublishedPose>& poses, size_t without) {
  ConsistencyScore c;
  c.without = without;
  std::vector<double> xy, yaw, sigma;
  size_t within = 0;
  for (const PublishedPose& p : poses) {
    Eigen::Isometry3d gt;
    if (!tool::InterpolatePose(groundtruth, p.t_ns, 0.5, &gt)) continue;
    const Eigen::Matrix3d r = p.pose.linear();
    const Eigen::Matrix2d s_xy = est::WorldXyCovariance(p.pose, p.covariance);
    const Eigen::Vector2d e = (p.pose.translation() - gt.translation()).head<2>();
    const double var_yaw = p.covariance(5, 5);
    if (s_xy.determinant() <= 0.0 || !(var_yaw > 0.0)) continue;
    const double nees = e.dot(s_xy.ldlt().solve(e));
    xy.push_back(nees);
    within += nees <= 5.99 ? 1 : 0;
    const double e_yaw = std::remainder(est::Yaw(r) - est::Yaw(gt.linear()), 2.0 * M_PI);
    yaw.push_back(e_yaw * e_yaw / var_yaw);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(s_xy);
    sigma.push_back(std::sqrt(std::max(es.eigenvalues()[1], 0.0)));
  }
  c.samples = xy.size();
  if (xy.size() < 3) return c;
  c.xy_nees_median = tool::Summarize(xy).median;
  c.xy_within_95 = static_cast<double>(within) / static_cast<double>(xy.size());
  c.yaw_nees_median = tool::Summarize(yaw).median;
  c.xy_sigma_median = tool::Summarize(sigma).median;
  return c;
}

MapScore ScoreMap(const std::vector<tool::ApPosition>& truth,
                  const std::vector<tool::ApPosition>& estimate,
                  const std::map<std::string, Eigen::Matrix3d>& covariances) {
  std::map<std::string, Eigen::Vector3d> est;
  for (const tool::ApPosition& a : estimate) est[a.id] = a.position;
  MapScore m;
  std::vector<double> xy, nees;
  for (const tool::ApPosition& t : truth) {
    auto it = est.find(t.id);
    if (it == est.end()) continue;
    ++m.found;
    const Eigen::Vector3d d = it->second - t.position;
    xy.push_back(d.head<2>().norm());
    m.z_max = std::max(m.z_max, std::abs(d.z()));
    auto c = covariances.find(t.id);
    if (c == covariances.end()) continue;
    const Eigen::Matrix2d s = c->second.topLeftCorner<2, 2>();
    if (s.determinant() > 0.0) nees.push_back(d.head<2>().dot(s.ldlt().solve(d.head<2>())));
  }
  if (!xy.empty()) {
    const tool::Stats s = tool::Summarize(xy);
    m.xy_median = s.median;
    m.xy_max = s.max;
  }
  if (!nees.empty()) m.xy_nees_median = tool::Summarize(nees).median;
  return m;
}

}  // namespace viwid::est::bench
