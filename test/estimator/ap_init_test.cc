// AP initialization: the RSSI-peak rule from a peak 2–4 m off, triangulation,
// an honest first uncertainty, and bearings recorded before initialization
// (even after their keyframes left the window) reaching the solution.
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "fixtures.h"
#include "viwid/estimator/ap_initializer.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {
namespace {

using testing::CirclePose;
using testing::TrueAzimuth;

constexpr double kRadius = 5.0;
constexpr double kSpeed = 0.5;
const Eigen::Vector3d kAp(2.5, 0.5, 2.5);
// Where the RSSI peaks: a point of the path 2.55 m from the AP (multipath,
// shadowing — DESIGN §6 measured 0.5–4.4 m).
const Eigen::Vector2d kFakePeak(5.0, 0.0);

struct Drive {
  double standstill_s = 0.0;  // stand at the start first
  double duration_s = 130.0;  // then drive the circle (2 laps ≈ 126 s)
};

// Feeds odometry at 20 Hz (exact) and bearings at 10 Hz (1° noise).
template <typename Callback>
void DriveCircle(Estimator* est, const Drive& d, Callback&& each_sample) {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 1.0 * M_PI / 180.0);
  const double dt = 0.05;
  const int n = static_cast<int>((d.standstill_s + d.duration_s) / dt);
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt;
    const double tm = std::max(0.0, t - d.standstill_s);
    const Eigen::Isometry3d pose = CirclePose(tm, kRadius, kSpeed);
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    if (k % 2 == 0) {
      BearingMeasurement b;
      b.t_ns = t_ns;
      b.ap_id = "ap";
      b.azimuth_rad = WrapAngle(TrueAzimuth(pose, est->options().body_T_array, kAp) + noise(rng));
      const double dist = std::max((pose.translation().head<2>() - kFakePeak).norm(), 0.5);
      b.rssi_dbm = -35.0 - 25.0 * std::log10(dist);
      est->AddBearing(b);
    }
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body = pose;
    est->AddOdometry(s);
    each_sample(t);
  }
}

bool HasAp(const Estimator& est) { return !est.smoother().aps().empty(); }
const ApTrack& TheAp(const Estimator& est) { return est.smoother().aps().at(0); }
double ApError(const Estimator& est) {
  const ApTrack& a = TheAp(est);
  return (Eigen::Vector2d(a.x[0], a.x[1]) - kAp.head<2>()).norm();
}

TEST(ApInit, RssiPeakTwoToFourMetresOffStillConvergesWithinOneMetre) {
  EstimatorOptions o;
  o.ap_init = ApInitMethod::kRssiPeak;
  Estimator est(o);
  double err_at_init = -1.0;
  double sigma_at_init = 0.0;
  double prior_sigma_at_init = 0.0;
  DriveCircle(&est, Drive{}, [&](double) {
    if (err_at_init < 0.0 && HasAp(est) && TheAp(est).state == ApState::kActive) {
      err_at_init = ApError(est);
      const ApEstimate e = est.ApMap().at(0);
      sigma_at_init = std::sqrt(e.covariance.topLeftCorner<2, 2>().eigenvalues().real().maxCoeff());
      prior_sigma_at_init = TheAp(est).init_prior_sigma_m;
      // Not mature: its bearings do not enter the marginalization prior yet.
      EXPECT_FALSE(TheAp(est).mature);
    }
  });
  std::printf("RSSI-peak init %.2f m off (its prior sigma %.1f m, published sigma after the first solve %.2f m), final %.2f m\n",
              err_at_init, prior_sigma_at_init, sigma_at_init, ApError(est));
  EXPECT_GE(err_at_init, 2.0);
  EXPECT_LE(err_at_init, 4.0);
  EXPECT_GE(prior_sigma_at_init, 2.0);  // honest: no tight pin at the guess
  EXPECT_LT(ApError(est), 1.0);
  EXPECT_TRUE(TheAp(est).mature);
}

TEST(ApInit, TriangulationConvergesWithinOneMetre) {
  EstimatorOptions o;
  o.ap_init = ApInitMethod::kTriangulation;
  Estimator est(o);
  double err_at_init = -1.0;
  DriveCircle(&est, Drive{}, [&](double) {
    if (err_at_init < 0.0 && HasAp(est) && TheAp(est).state == ApState::kActive) err_at_init = ApError(est);
  });
  std::printf("triangulation init %.2f m off, final %.2f m\n", err_at_init, ApError(est));
  ASSERT_GE(err_at_init, 0.0);
  EXPECT_LT(err_at_init, 1.5);
  EXPECT_LT(ApError(est), 0.5);
}

TEST(ApInit, BearingsBeforeInitializationReachTheSolution) {
  // 40 s standing still (no baseline: triangulation impossible) with a 20 s
  // window: the early bearings' keyframes are marginalized before the AP
  // exists. They must come back as fixed-pose rays once it is initialized.
  EstimatorOptions o;
  o.ap_init = ApInitMethod::kTriangulation;
  o.window_s = 20.0;
  Estimator est(o);
  Drive d;
  d.standstill_s = 40.0;
  bool buffering_after_window = false;
  int before_init = -1, from_standstill = -1;
  size_t rays_at_init = 0;
  DriveCircle(&est, d, [&](double t) {
    if (!HasAp(est)) return;
    const ApTrack& ap = TheAp(est);
    if (t > 30.0 && t < 40.0) buffering_after_window = ap.state == ApState::kBuffering;
    if (before_init < 0 && ap.state == ApState::kActive) {
      // Right at initialization: the AP's factors include the early bearings.
      before_init = from_standstill = 0;
      rays_at_init = ap.fixed_rays.size();
      for (const FixedRay& r : ap.fixed_rays) {
        before_init += r.t_ns < ap.initialized_ns ? 1 : 0;
        from_standstill += r.t_ns < static_cast<int64_t>(40e9) ? 1 : 0;
      }
    }
  });
  EXPECT_TRUE(buffering_after_window);
  ASSERT_EQ(TheAp(est).state, ApState::kActive);
  std::printf("at initialization: fixed rays %zu, recorded before it %d, during the standstill %d; final AP error %.2f m\n",
              rays_at_init, before_init, from_standstill, ApError(est));
  EXPECT_GT(from_standstill, 0);
  EXPECT_GT(before_init, 0);
  EXPECT_TRUE(TheAp(est).mature);
  EXPECT_LT(ApError(est), 0.5);
  EXPECT_LT(ApError(est), 0.5);
}

TEST(ApInit, RssiPeakTrackerFiresOnceAfterTheMaximum) {
  RssiPeakTracker tr;
  RssiPeakOptions o;
  std::optional<Eigen::Vector3d> fired;
  int fires = 0;
  for (int k = 0; k < 400; ++k) {
    const double x = -10.0 + 0.05 * k;
    const double rssi = -40.0 - 2.0 * std::abs(x - 3.0);
    auto r = tr.Update(static_cast<int64_t>(k * 1e8), rssi, Eigen::Vector3d(x, 0, 0), o);
    if (r) {
      fired = r;
      ++fires;
    }
  }
  ASSERT_TRUE(fired.has_value());
  EXPECT_EQ(fires, 1);
  EXPECT_NEAR(fired->x(), 3.0, 0.8);  // the EMA lags the true maximum a little
}

TEST(ApInit, TriangulationRefusesAGhostAmongTheRayOrigins) {
  // Near-parallel rays from a straight segment all pointing ahead: a point
  // just ahead of the last origin is consistent with them, the AP is not
  // determined. Must be refused (no spread / median range too short).
  std::vector<Ray2> rays;
  for (int i = 0; i < 30; ++i) {
    Ray2 r;
    r.origin = Eigen::Vector2d(0.1 * i, 0.0);
    r.azimuth_rad = 0.02 * ((i * 7) % 5 - 2);
    r.t_ns = static_cast<int64_t>(i * 5e8);
    rays.push_back(r);
  }
  TriangulationOptions o;
  EXPECT_FALSE(TriangulateRays(rays, o).has_value());
}

// A linear array's ray (ambiguous: θ or π − θ in the array frame) from
// `origin` with the array's +x at world yaw `array_yaw`, towards `ap`.
Ray2 LinearArrayRay(const Eigen::Vector2d& origin, double array_yaw, const Eigen::Vector2d& ap,
                    int i) {
  const Eigen::Vector2d d = ap - origin;
  const double z = std::asin(std::sin(std::atan2(d.y(), d.x()) - array_yaw)) +
                   0.01 * ((i * 7) % 5 - 2);  // front-folded report, a little noise
  Ray2 r;
  r.origin = origin;
  r.azimuth_rad = WrapAngle(array_yaw + z);
  r.mirror_azimuth_rad = WrapAngle(array_yaw + M_PI - z);
  r.array_yaw_rad = array_yaw;
  r.ambiguous = true;
  r.t_ns = static_cast<int64_t>(i * 5e8);
  return r;
}

TEST(ApInit, AmbiguousRaysAreTriangulatedOnlyOnceTheMirrorImageIsRejected) {
  // Driving straight along the linear array's axis, the AP's mirror image
  // about the path explains every ray as well as the AP: undecided, refused.
  // After a 90° turn the mirror images of the two legs disagree and the AP
  // wins.
  const Eigen::Vector2d ap(5.0, 4.0);
  std::vector<Ray2> rays;
  int i = 0;
  for (double x = 0.0; x <= 10.0; x += 0.25)
    rays.push_back(LinearArrayRay({x, 0.0}, M_PI / 2, ap, i++));
  TriangulationOptions o;
  EXPECT_FALSE(TriangulateRays(rays, o).has_value());
  o.alternative_distance_m = 0.0;  // without the test the mirror may win
  const std::optional<TriangulationResult> any = TriangulateRays(rays, o);
  ASSERT_TRUE(any.has_value());
  EXPECT_NEAR(std::abs(any->position.y()), 4.0, 0.3);
  EXPECT_LT(BestAlternativeScore(rays, ap, TriangulationOptions()) - ScoreRays(rays, ap, o), 1.0);

  for (double y = 0.0; y <= 8.0; y += 0.25)
    rays.push_back(LinearArrayRay({10.0, y}, M_PI, ap, i++));
  const std::optional<TriangulationResult> res = TriangulateRays(rays, TriangulationOptions());
  ASSERT_TRUE(res.has_value());
  EXPECT_LT((res->position - ap).norm(), 0.3);
  EXPECT_GE(res->alternative_score - res->score, TriangulationOptions().ambiguous_min_margin);
}

}  // namespace
}  // namespace viwid::est
