// AP initialization (DESIGN §5, §6): the first estimate of an AP's position.
//
// RssiPeakTracker — the paper's rule (§III-C): smooth the AP's RSSI with an
// exponential moving average; when it has passed a maximum (dropped by
// drop_db below the best value, at least hold_s after it) the AP is placed at
// the robot position of the maximum plus a small (≤ 0.1 m) offset. RSSI peaks
// are measured to be 0.5–4.4 m from the true AP, so the estimate carries a
// loose covariance (sigma_m), never a tight pin.
//
// TriangulateRays — robust intersection of 2D rays from several poses:
// RANSAC over ray pairs (intersection in front of both, enough angle between
// them; for an ambiguous ray either branch), scored by the number of rays
// within inlier_rad of the candidate, then Gauss-Newton with Cauchy weights
// on the inliers (ambiguous rays count only where the candidate is in the
// linear array's usable field of view). Accepted only with enough inliers (a majority), from
// enough distinct time blocks (one correlated bad stretch must not suffice),
// enough angular spread of the inlier rays around the point, the point not
// among the ray origins, and a small enough position σ (from the ray
// information, σ inflated by sigma_inflation for the correlation of
// successive bearings and the per-AP bias).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace viwid::est {

struct RssiPeakOptions {
  double time_constant_s = 1.5;
  double drop_db = 4.0;
  double hold_s = 2.0;
  int min_samples = 20;
};

class RssiPeakTracker {
 public:
  // Feeds one RSSI sample at the robot's estimated position; returns the
  // position of the peak when a maximum has been passed (once).
  std::optional<Eigen::Vector3d> Update(int64_t t_ns, double rssi_dbm,
                                        const Eigen::Vector3d& robot_position,
                                        const RssiPeakOptions& options);
  bool fired() const { return fired_; }
  void Reset() { *this = RssiPeakTracker(); }

 private:
  bool have_ = false;
  bool fired_ = false;
  int count_ = 0;
  int64_t last_t_ = 0;
  double ema_ = 0.0;
  double best_ = 0.0;
  int64_t best_t_ = 0;
  Eigen::Vector3d best_position_ = Eigen::Vector3d::Zero();
};

// One ray in the world's horizontal plane.
struct Ray2 {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double azimuth_rad = 0.0;          // world direction of the measured bearing
  double mirror_azimuth_rad = 0.0;   // world direction of the π − z branch (ambiguous)
  bool ambiguous = false;
  int64_t t_ns = 0;                  // measurement time (independence of the support)
  double array_yaw_rad = 0.0;        // world yaw of the array's +x (ambiguous rays)
};

struct TriangulationOptions {
  int min_rays = 12;
  int min_inliers = 10;
  double min_inlier_fraction = 0.5;
  double inlier_rad = 0.2;
  double sigma_rad = 0.08;
  double sigma_inflation = 2.0;
  double min_spread_rad = 0.6;      // angular extent of the inlier rays seen from the point
  double max_sigma_m = 1.0;         // largest horizontal σ accepted
  double min_median_range_m = 1.0;  // a point among the ray origins is a ghost, not an AP
  // Bearing errors come in correlated stretches of up to seconds; a bad
  // stretch alone can make a few rays agree on a ghost. The inliers must come
  // from at least this many distinct time blocks of block_s.
  int min_time_blocks = 6;
  double block_s = 2.0;
  double min_range_m = 0.3;
  double max_range_m = 60.0;
  double min_pair_angle_rad = 0.15;
  int ransac_iterations = 300;
  // Ambiguous (linear-array) rays whose predicted direction is within this
  // of broadside only: towards end-fire the reports are garbage pulled
  // towards broadside (DESIGN §6), so such a ray neither supports nor
  // contradicts a candidate.
  double endfire_limit_rad = 1.05;
  // Ambiguous rays only: the best hypothesis at least alternative_distance_m
  // from the estimate (BestAlternativeScore) must cost at least
  // ambiguous_min_margin more (MSAC units ≈ rays it explains worse) than
  // the estimate, else the triangulation is refused as undecided.
  double alternative_distance_m = 1.5;
  double ambiguous_min_margin = 3.0;
  uint64_t seed = 1;
};

struct TriangulationResult {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  int inliers = 0;
  double spread_rad = 0.0;
  double score = 0.0;                                                  // MSAC cost
  double alternative_score = std::numeric_limits<double>::infinity();  // ambiguous rays
};

std::optional<TriangulationResult> TriangulateRays(const std::vector<Ray2>& rays,
                                                   const TriangulationOptions& options);

// The robust (MSAC) cost of a point against rays, as RANSAC scores it:
// Σ min(e²/inlier², 1), an uninformative ambiguous ray ½, a ray too close 1.
double ScoreRays(const std::vector<Ray2>& rays, const Eigen::Vector2d& point,
                 const TriangulationOptions& options);

// The MSAC cost of the best other explanation of the rays: the lowest over
// the RANSAC hypotheses (refined) at least options.alternative_distance_m
// from `point`; +inf if there is none. For linear arrays, whose rays a
// mirror image or a ghost can also explain.
double BestAlternativeScore(const std::vector<Ray2>& rays, const Eigen::Vector2d& point,
                            const TriangulationOptions& options);

// Angular extent (radians, [0, 2π)) of the directions from `point` to the
// origins: 2π minus the largest gap between them.
double AngularSpread(const Eigen::Vector2d& point, const std::vector<Eigen::Vector2d>& origins);

// Horizontal information of a point from rays (bearing σ each): Σ nnᵀ/(σρ)²,
// n the unit normal of the ray direction, ρ the range.
Eigen::Matrix2d RayInformation(const Eigen::Vector2d& point,
                               const std::vector<Eigen::Vector2d>& origins,
                               const std::vector<double>& sigmas);

}  // namespace viwid::est
