#include "viwid/tool/eval.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "viwid/tool/errors.h"

namespace viwid::tool {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  // Angle of aᵀb through the quaternion: accurate for small angles, where
  // acos((tr - 1) / 2) loses half its digits.
  const Eigen::Quaterniond q(a.transpose() * b);
  const double v = q.vec().norm();
  return 2.0 * std::atan2(v, std::abs(q.w())) * kRadToDeg;
}

struct Matched {
  std::vector<int64_t> t_ns;
  std::vector<Eigen::Isometry3d> gt, est;
};

Matched Associate(const Trajectory& gt, const Trajectory& est, double max_gap_s) {
  Matched m;
  for (const StampedPose& e : est) {
    Eigen::Isometry3d g;
    if (!InterpolatePose(gt, e.t_ns, max_gap_s, &g)) continue;
    m.t_ns.push_back(e.t_ns);
    m.gt.push_back(g);
    m.est.push_back(e.pose);
  }
  return m;
}

AlignedResult ErrorsUnder(const Matched& m, const Eigen::Isometry3d& align) {
  AlignedResult r;
  r.alignment = align;
  for (size_t i = 0; i < m.t_ns.size(); ++i) {
    const Eigen::Isometry3d e = align * m.est[i];
    const Eigen::Vector3d d = e.translation() - m.gt[i].translation();
    r.errors.t_ns.push_back(m.t_ns[i]);
    r.errors.trans_m.push_back(d.norm());
    r.errors.trans_xy_m.push_back(d.head<2>().norm());
    r.errors.rot_deg.push_back(RotationAngleDeg(m.gt[i].linear(), e.linear()));
  }
  r.trans = Summarize(r.errors.trans_m);
  r.trans_xy = Summarize(r.errors.trans_xy_m);
  r.rot_deg = Summarize(r.errors.rot_deg);
  return r;
}

// Rigid alignment gt ≈ T · est of the positions (Umeyama, no scale).
Eigen::Isometry3d Se3Alignment(const Matched& m) {
  Eigen::Matrix3Xd src(3, m.est.size()), dst(3, m.gt.size());
  for (size_t i = 0; i < m.est.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = m.est[i].translation();
    dst.col(static_cast<Eigen::Index>(i)) = m.gt[i].translation();
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = Eigen::umeyama(src, dst, false);
  return t;
}

// The same in the x-y plane: rotation about z and an x-y translation, z untouched.
Eigen::Isometry3d Se2Alignment(const Matched& m) {
  // Dynamic-size matrices: GCC 12 warns (falsely, -Wstringop-overread) inside
  // Eigen's umeyama when instantiated for fixed 2-row ones.
  Eigen::MatrixXd src(2, m.est.size()), dst(2, m.gt.size());
  for (size_t i = 0; i < m.est.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = m.est[i].translation().head<2>();
    dst.col(static_cast<Eigen::Index>(i)) = m.gt[i].translation().head<2>();
  }
  const Eigen::MatrixXd h = Eigen::umeyama(src, dst, false);  // 3x3 homogeneous
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().topLeftCorner<2, 2>() = h.topLeftCorner(2, 2);
  t.translation().head<2>() = h.block(0, 2, 2, 1);
  return t;
}

}  // namespace

double Percentile(const std::vector<double>& sorted, double p) {
  const double pos = p / 100.0 * static_cast<double>(sorted.size() - 1);
  const size_t k = static_cast<size_t>(std::floor(pos));
  if (k + 1 >= sorted.size()) return sorted.back();
  const double f = pos - static_cast<double>(k);
  return sorted[k] + f * (sorted[k + 1] - sorted[k]);
}

Stats Summarize(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0, sq = 0;
  for (double x : v) {
    sum += x;
    sq += x * x;
  }
  s.mean = sum / static_cast<double>(v.size());
  s.rmse = std::sqrt(sq / static_cast<double>(v.size()));
  s.median = Percentile(v, 50);
  s.p90 = Percentile(v, 90);
  s.p99 = Percentile(v, 99);
  s.max = v.back();
  return s;
}

bool InterpolatePose(const Trajectory& tr, int64_t t_ns, double max_gap_s,
                     Eigen::Isometry3d* pose) {
  auto it = std::lower_bound(tr.begin(), tr.end(), t_ns,
                             [](const StampedPose& p, int64_t t) { return p.t_ns < t; });
  if (it == tr.end()) return false;
  if (it->t_ns == t_ns) {
    *pose = it->pose;
    return true;
  }
  if (it == tr.begin()) return false;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double gap = static_cast<double>(b.t_ns - a.t_ns) * 1e-9;
  if (gap > max_gap_s) return false;
  const double f = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const Eigen::Quaterniond qa(a.pose.linear()), qb(b.pose.linear());
  *pose = Eigen::Isometry3d::Identity();
  pose->linear() = qa.slerp(f, qb).toRotationMatrix();
  pose->translation() = (1 - f) * a.pose.translation() + f * b.pose.translation();
  return true;
}

TrajectoryResult EvaluateTrajectory(const Trajectory& gt, const Trajectory& est,
                                    const EvalOptions& options) {
  const Matched m = Associate(gt, est, options.max_gap_s);
  if (m.t_ns.size() < 3) {
    throw InputError("only " + std::to_string(m.t_ns.size()) +
                     " estimate poses fall within the ground truth's time span; need at least 3");
  }
  TrajectoryResult r;
  r.estimate_poses = est.size();
  r.matched = m.t_ns.size();
  r.duration_s = static_cast<double>(m.t_ns.back() - m.t_ns.front()) * 1e-9;
  for (size_t i = 1; i < m.gt.size(); ++i) {
    r.gt_length_m += (m.gt[i].translation() - m.gt[i - 1].translation()).norm();
  }
  r.unaligned = ErrorsUnder(m, Eigen::Isometry3d::Identity());
  r.se3 = ErrorsUnder(m, Se3Alignment(m));
  r.se2 = ErrorsUnder(m, Se2Alignment(m));

  // Relative pose error: for each i the first j with t_j >= t_i + delta,
  // E = (G_i⁻¹ G_j)⁻¹ (E_i⁻¹ E_j). Independent of any global alignment.
  r.rpe_delta_s = options.rpe_delta_s;
  const int64_t delta_ns = static_cast<int64_t>(std::llround(options.rpe_delta_s * 1e9));
  std::vector<double> rt, rr;
  size_t j = 0;
  for (size_t i = 0; i < m.t_ns.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < m.t_ns.size() && m.t_ns[j] < m.t_ns[i] + delta_ns) ++j;
    if (j >= m.t_ns.size()) break;
    const Eigen::Isometry3d dg = m.gt[i].inverse() * m.gt[j];
    const Eigen::Isometry3d de = m.est[i].inverse() * m.est[j];
    const Eigen::Isometry3d e = dg.inverse() * de;
    rt.push_back(e.translation().norm());
    rr.push_back(RotationAngleDeg(Eigen::Matrix3d::Identity(), e.linear()));
  }
  r.rpe_trans_m = Summarize(rt);
  r.rpe_rot_deg = Summarize(rr);
  return r;
}

ApResult EvaluateAps(const std::vector<ApPosition>& truth, const std::vector<ApPosition>& estimate,
                     const Eigen::Isometry3d& se3_alignment) {
  ApResult r;
  std::map<std::string, Eigen::Vector3d> est;
  for (const ApPosition& a : estimate) est[a.id] = a.position;
  std::vector<double> e, exy, e3;
  for (const ApPosition& t : truth) {
    ApError ae;
    ae.id = t.id;
    ae.truth = t.position;
    auto it = est.find(t.id);
    if (it != est.end()) {
      ae.estimated = true;
      ae.estimate = it->second;
      const Eigen::Vector3d d = ae.estimate - ae.truth;
      const Eigen::Vector3d da = se3_alignment * ae.estimate - ae.truth;
      ae.error_m = d.norm();
      ae.error_xy_m = d.head<2>().norm();
      ae.error_se3_m = da.norm();
      ae.error_se3_xy_m = da.head<2>().norm();
      e.push_back(ae.error_m);
      exy.push_back(ae.error_xy_m);
      e3.push_back(ae.error_se3_m);
    }
    r.aps.push_back(ae);
  }
  for (const auto& [id, pos] : est) {
    const bool in_truth = std::any_of(truth.begin(), truth.end(),
                                      [&id = id](const ApPosition& t) { return t.id == id; });
    if (!in_truth) ++r.extra_estimated;
  }
  r.error_m = Summarize(e);
  r.error_xy_m = Summarize(exy);
  r.error_se3_m = Summarize(e3);
  return r;
}

}  // namespace viwid::tool
