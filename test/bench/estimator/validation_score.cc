#include "validation_score.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "viwid/estimator/pose.h"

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

MapScore ScoreMap(const std::vector<tool::ApPosition>& truth,
                  const std::vector<tool::ApPosition>& estimate) {
  std::map<std::string, Eigen::Vector3d> est;
  for (const tool::ApPosition& a : estimate) est[a.id] = a.position;
  MapScore m;
  std::vector<double> xy;
  for (const tool::ApPosition& t : truth) {
    auto it = est.find(t.id);
    if (it == est.end()) continue;
    ++m.found;
    const Eigen::Vector3d d = it->second - t.position;
    xy.push_back(d.head<2>().norm());
    m.z_max = std::max(m.z_max, std::abs(d.z()));
  }
  if (!xy.empty()) {
    const tool::Stats s = tool::Summarize(xy);
    m.xy_median = s.median;
    m.xy_max = s.max;
  }
  return m;
}

}  // namespace viwid::est::bench
