#include "viwid/estimator/ap_initializer.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "viwid/estimator/pose.h"

namespace viwid::est {

std::optional<Eigen::Vector3d> RssiPeakTracker::Update(int64_t t_ns, double rssi_dbm,
                                                       const Eigen::Vector3d& robot_position,
                                                       const RssiPeakOptions& o) {
  if (fired_ || !std::isfinite(rssi_dbm)) return std::nullopt;
  if (!have_) {
    have_ = true;
    ema_ = rssi_dbm;
  } else {
    const double dt = std::max(0.0, 1e-9 * static_cast<double>(t_ns - last_t_));
    const double alpha = 1.0 - std::exp(-dt / std::max(o.time_constant_s, 1e-3));
    ema_ += alpha * (rssi_dbm - ema_);
  }
  last_t_ = t_ns;
  ++count_;
  if (count_ < o.min_samples) return std::nullopt;
  if (count_ == o.min_samples || ema_ > best_) {
    best_ = ema_;
    best_t_ = t_ns;
    best_position_ = robot_position;
    return std::nullopt;
  }
  if (ema_ < best_ - o.drop_db && 1e-9 * static_cast<double>(t_ns - best_t_) >= o.hold_s) {
    fired_ = true;
    return best_position_;
  }
  return std::nullopt;
}

namespace {

// Residual of a ray against a point; *informative is false for an ambiguous
// ray that would see the point near end-fire.
double RayResidual(const Ray2& ray, const Eigen::Vector2d& p, double* range,
                   bool* informative = nullptr, double endfire_limit = M_PI) {
  const Eigen::Vector2d d = p - ray.origin;
  *range = d.norm();
  const double h = std::atan2(d.y(), d.x());
  if (informative != nullptr) {
    *informative = !ray.ambiguous ||
                   std::abs(std::asin(std::sin(h - ray.array_yaw_rad))) <= endfire_limit;
  }
  const double r1 = WrapAngle(h - ray.azimuth_rad);
  if (!ray.ambiguous) return r1;
  const double r2 = WrapAngle(h - ray.mirror_azimuth_rad);
  return std::abs(r2) < std::abs(r1) ? r2 : r1;
}

Eigen::Vector2d Direction(double a) { return Eigen::Vector2d(std::cos(a), std::sin(a)); }

}  // namespace

double AngularSpread(const Eigen::Vector2d& point, const std::vector<Eigen::Vector2d>& origins) {
  if (origins.size() < 2) return 0.0;
  std::vector<double> a;
  a.reserve(origins.size());
  for (const Eigen::Vector2d& o : origins) a.push_back(std::atan2(o.y() - point.y(), o.x() - point.x()));
  std::sort(a.begin(), a.end());
  double max_gap = a.front() + 2.0 * M_PI - a.back();
  for (size_t i = 1; i < a.size(); ++i) max_gap = std::max(max_gap, a[i] - a[i - 1]);
  return 2.0 * M_PI - max_gap;
}

Eigen::Matrix2d RayInformation(const Eigen::Vector2d& point,
                               const std::vector<Eigen::Vector2d>& origins,
                               const std::vector<double>& sigmas) {
  Eigen::Matrix2d info = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < origins.size(); ++i) {
    const Eigen::Vector2d d = point - origins[i];
    // Near rays are capped at 2 m: their angular information on the point is
    // real only if the point is right, and a ghost among the ray origins
    // (DESIGN §6: correlated bad stretches) must not look certain.
    const double r2 = std::max(d.squaredNorm(), 4.0);
    const Eigen::Vector2d j = Eigen::Vector2d(-d.y(), d.x()) / r2;  // ∂h/∂p
    info += j * j.transpose() / (sigmas[i] * sigmas[i]);
  }
  return info;
}

double ScoreRays(const std::vector<Ray2>& rays, const Eigen::Vector2d& p,
                 const TriangulationOptions& o) {
  double score = 0.0;
  for (const Ray2& r : rays) {
    double range = 0.0;
    bool informative = true;
    const double e = RayResidual(r, p, &range, &informative, o.endfire_limit_rad);
    // An uninformative ray costs half an outlier: a candidate that hides in
    // the linear arrays' blind cones does not win by it.
    score += range < o.min_range_m ? 1.0
             : !informative        ? 0.5
                                   : std::min(e * e / (o.inlier_rad * o.inlier_rad), 1.0);
  }
  return score;
}

namespace {

struct Candidate {
  Eigen::Vector2d point;
  double score;
};

// RANSAC hypotheses: the intersections of random ray pairs (for an ambiguous
// ray either branch), in front of both, each with its MSAC score.
std::vector<Candidate> RansacCandidates(const std::vector<Ray2>& rays,
                                        const TriangulationOptions& o) {
  std::vector<Candidate> out;
  const int n = static_cast<int>(rays.size());
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::bernoulli_distribution coin(0.5);
  const double sin_min = std::sin(o.min_pair_angle_rad);
  for (int it = 0; it < o.ransac_iterations; ++it) {
    const int i = pick(rng);
    const int j = pick(rng);
    if (i == j) continue;
    const Ray2& a = rays[i];
    const Ray2& b = rays[j];
    const Eigen::Vector2d da = Direction(a.ambiguous && coin(rng) ? a.mirror_azimuth_rad : a.azimuth_rad);
    const Eigen::Vector2d db = Direction(b.ambiguous && coin(rng) ? b.mirror_azimuth_rad : b.azimuth_rad);
    const double det = da.x() * (-db.y()) - da.y() * (-db.x());
    if (std::abs(det) < sin_min) continue;
    const Eigen::Vector2d rhs = b.origin - a.origin;
    const double s = (rhs.x() * (-db.y()) - rhs.y() * (-db.x())) / det;
    const double u = (da.x() * rhs.y() - da.y() * rhs.x()) / det;
    if (s < o.min_range_m || u < o.min_range_m || s > o.max_range_m || u > o.max_range_m) continue;
    const Eigen::Vector2d p = a.origin + s * da;
    out.push_back({p, ScoreRays(rays, p, o)});
  }
  return out;
}

// The lowest-scoring candidate (the first of equals); nullptr if none.
const Candidate* BestOf(const std::vector<Candidate>& candidates) {
  const Candidate* best = nullptr;
  for (const Candidate& c : candidates) {
    if (best == nullptr || c.score < best->score) best = &c;
  }
  return best;
}

// Gauss-Newton with Cauchy weights (scale 2σ) on the rays near the point.
std::optional<Eigen::Vector2d> Refine(const std::vector<Ray2>& rays, Eigen::Vector2d p,
                                      const TriangulationOptions& o) {
  const double c2 = 4.0 * o.sigma_rad * o.sigma_rad;
  for (int iter = 0; iter < 15; ++iter) {
    Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (const Ray2& r : rays) {
      double range = 0.0;
      bool informative = true;
      const double e = RayResidual(r, p, &range, &informative, o.endfire_limit_rad);
      if (!informative || range < o.min_range_m || std::abs(e) > 2.0 * o.inlier_rad) continue;
      const Eigen::Vector2d d = p - r.origin;
      const Eigen::Vector2d J = Eigen::Vector2d(-d.y(), d.x()) / d.squaredNorm();
      const double w = 1.0 / (1.0 + e * e / c2);
      H += w * J * J.transpose();
      g += w * J * e;
    }
    if (H.determinant() <= 1e-12) return std::nullopt;
    const Eigen::Vector2d step = -H.ldlt().solve(g);
    p += step;
    if (!p.allFinite()) return std::nullopt;
    if (step.norm() < 1e-4) break;
  }
  return p;
}

double AlternativeScore(const std::vector<Ray2>& rays, const std::vector<Candidate>& candidates,
                        const Eigen::Vector2d& point, const TriangulationOptions& o) {
  double best = std::numeric_limits<double>::infinity();
  if (o.alternative_distance_m <= 0.0) return best;  // the check is off
  std::vector<Candidate> far;
  for (const Candidate& c : candidates) {
    if ((c.point - point).norm() >= o.alternative_distance_m) far.push_back(c);
  }
  const Candidate* alt = BestOf(far);
  if (alt == nullptr) return best;
  best = alt->score;
  // Refined, so that it competes on equal terms with a refined estimate;
  // refinement that walks back into the point's own basin does not count.
  const std::optional<Eigen::Vector2d> refined = Refine(rays, alt->point, o);
  if (refined && (*refined - point).norm() >= o.alternative_distance_m) {
    best = std::min(best, ScoreRays(rays, *refined, o));
  }
  return best;
}

}  // namespace

double BestAlternativeScore(const std::vector<Ray2>& rays, const Eigen::Vector2d& point,
                            const TriangulationOptions& o) {
  if (rays.size() < 2) return std::numeric_limits<double>::infinity();
  return AlternativeScore(rays, RansacCandidates(rays, o), point, o);
}

std::optional<TriangulationResult> TriangulateRays(const std::vector<Ray2>& rays,
                                                   const TriangulationOptions& o) {
  const int n = static_cast<int>(rays.size());
  if (n < std::max(o.min_rays, 2)) return std::nullopt;
  const std::vector<Candidate> candidates = RansacCandidates(rays, o);
  const Candidate* best = BestOf(candidates);
  if (best == nullptr) return std::nullopt;
  const std::optional<Eigen::Vector2d> refined = Refine(rays, best->point, o);
  if (!refined) return std::nullopt;
  const Eigen::Vector2d p = *refined;

  TriangulationResult res;
  res.position = p;
  std::vector<Eigen::Vector2d> inlier_origins;
  std::vector<double> ranges;
  std::vector<int64_t> blocks;
  const int64_t block_ns = std::max<int64_t>(1, static_cast<int64_t>(o.block_s * 1e9));
  int informative_rays = 0;
  for (const Ray2& r : rays) {
    double range = 0.0;
    bool informative = true;
    const double e = RayResidual(r, p, &range, &informative, o.endfire_limit_rad);
    if (!informative) continue;
    ++informative_rays;
    if (range >= o.min_range_m && std::abs(e) <= o.inlier_rad) {
      inlier_origins.push_back(r.origin);
      ranges.push_back(range);
      blocks.push_back(r.t_ns / block_ns);
    }
  }
  res.inliers = static_cast<int>(inlier_origins.size());
  if (res.inliers < o.min_inliers || res.inliers < o.min_inlier_fraction * informative_rays ||
      informative_rays < o.min_inlier_fraction * n) {
    return std::nullopt;
  }
  std::sort(blocks.begin(), blocks.end());
  const int distinct = static_cast<int>(std::unique(blocks.begin(), blocks.end()) - blocks.begin());
  if (distinct < o.min_time_blocks) return std::nullopt;
  std::nth_element(ranges.begin(), ranges.begin() + static_cast<long>(ranges.size() / 2), ranges.end());
  if (ranges[ranges.size() / 2] < o.min_median_range_m) return std::nullopt;
  res.spread_rad = AngularSpread(p, inlier_origins);
  if (res.spread_rad < o.min_spread_rad) return std::nullopt;
  const double s = o.sigma_rad * o.sigma_inflation;
  const Eigen::Matrix2d info =
      RayInformation(p, inlier_origins, std::vector<double>(inlier_origins.size(), s));
  if (info.determinant() <= 1e-12) return std::nullopt;
  res.covariance = info.inverse();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(res.covariance);
  if (std::sqrt(std::max(es.eigenvalues()[1], 0.0)) > o.max_sigma_m) return std::nullopt;
  res.score = ScoreRays(rays, p, o);
  const bool any_ambiguous =
      std::any_of(rays.begin(), rays.end(), [](const Ray2& r) { return r.ambiguous; });
  if (any_ambiguous) {
    // Linear arrays: a mirror image or a ghost of end-fire garbage can
    // explain the rays nearly as well as the AP; only a decisive margin
    // (rays that the alternative cannot explain) counts.
    res.alternative_score = AlternativeScore(rays, candidates, p, o);
    if (res.alternative_score - res.score < o.ambiguous_min_margin) return std::nullopt;
  }
  return res;
}

}  // namespace viwid::est
