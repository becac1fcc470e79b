// TurnConsistency on a robot that turns back and forth among fixed APs, with
// bearings made from the geometry (plus noise) and then spoiled the ways a
// wrong configuration spoils them. The CSI-level cases (a permuted array
// through the real frontend) are in test/daemon/turn_consistency_pipeline_test.cc.
#include "viwid/estimator/turn_consistency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

namespace viwid::est {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) {
  double r = std::remainder(a, 2.0 * kPi);
  return r <= -kPi ? r + 2.0 * kPi : r;
}

struct Drive {
  double duration_s = 120.0;
  double turn_amplitude_rad = 1.5;  // yaw swings +-86 deg
  double turn_period_s = 8.0;
  double speed_mps = 0.05;          // creeping: turns are nearly on the spot
  double noise_rad = 0.05;          // ~3 deg bearing noise
  double outlier_share = 0.0;       // bearings replaced by a uniformly random direction
  bool ambiguous = false;
};

// Runs the drive through a TurnConsistency; `spoil` maps the true array-frame
// azimuth to what the (mis)configured array reports.
TurnConsistencyReport RunDrive(const Drive& d, const std::function<double(double)>& spoil,
                               const Eigen::Matrix3d& body_R_array = Eigen::Matrix3d::Identity(),
                               bool array_upside_down = false) {
  TurnConsistency check({}, body_R_array);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, d.noise_rad);
  std::uniform_real_distribution<double> uniform(-kPi, kPi);
  std::bernoulli_distribution outlier(d.outlier_share);
  const Eigen::Vector2d aps[] = {{6.0, 1.0}, {-4.0, 5.0}, {2.0, -7.0}};
  const char* ids[] = {"a", "b", "c"};
  for (int i = 0; i <= static_cast<int>(d.duration_s * 100); ++i) {
    const double t = i / 100.0;
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    const double yaw = d.turn_amplitude_rad * std::sin(2.0 * kPi * t / d.turn_period_s) + 0.1 * t;
    const Eigen::Vector2d xy(d.speed_mps * t, 0.0);
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.odom_T_body.translation() << xy, 0.0;
    check.AddOdometry(s);
    if (i % 10 != 5) continue;  // bearings at 10 Hz per AP, between odometry samples
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector2d rel = aps[a] - xy;
      double truth = Wrap(std::atan2(rel.y(), rel.x()) - yaw);  // body frame
      // An array mounted upside down sees the world mirrored.
      if (array_upside_down) truth = -truth;
      BearingMeasurement b;
      b.t_ns = t_ns - 5'000'000;
      b.ap_id = ids[a];
      b.azimuth_rad = Wrap(spoil(truth) + noise(rng));
      if (outlier(rng)) b.azimuth_rad = uniform(rng);
      b.front_back_ambiguous = d.ambiguous;
      check.AddBearing(b);
    }
  }
  return check.Report();
}

TEST(TurnConsistency, CorrectArrayIsConsistentPerApAndOverall) {
  const TurnConsistencyReport r = RunDrive(Drive{}, [](double a) { return a; });
  EXPECT_EQ(r.overall.verdict, TurnVerdict::kConsistent);
  EXPECT_NEAR(r.overall.median_ratio, 1.0, 0.05);
  EXPECT_GE(r.overall.turns, 50);
  ASSERT_EQ(r.aps.size(), 3u);
  for (const auto& ap : r.aps) EXPECT_EQ(ap.verdict, TurnVerdict::kConsistent) << ap.ap_id;
}

TEST(TurnConsistency, NoisyBearingsOfARightArrayAreStillConsistent) {
  // Worse than DESIGN §6's real-data figures (median 7-8 deg, p90 32-42 deg):
  // 11 deg Gaussian noise and a quarter of the bearings pointing anywhere.
  // Most single turns disagree; the median ratio does not.
  Drive d;
  d.noise_rad = 0.2;
  d.outlier_share = 0.25;
  const TurnConsistencyReport r = RunDrive(d, [](double a) { return a; });
  EXPECT_EQ(r.overall.verdict, TurnVerdict::kConsistent);
  EXPECT_LT(r.overall.agreeing, 0.6);
  // The same noise on a mirrored array is still caught.
  EXPECT_EQ(RunDrive(d, [](double a) { return -a; }).overall.verdict, TurnVerdict::kMovesWithYaw);
}

TEST(TurnConsistency, MirroredArrayMovesWithTheYaw) {
  const TurnConsistencyReport r = RunDrive(Drive{}, [](double a) { return -a; });
  EXPECT_EQ(r.overall.verdict, TurnVerdict::kMovesWithYaw);
  EXPECT_NEAR(r.overall.median_ratio, -1.0, 0.05);
  EXPECT_NE(std::string(LikelyCause(r.overall.verdict)).find("mirrored"), std::string::npos);
}

TEST(TurnConsistency, ARotatedOrderLooksLikeAMountingYawAndPasses) {
  // A cyclic shift of a square's order adds a constant: only the detect tool sees it.
  const TurnConsistencyReport r = RunDrive(Drive{}, [](double a) { return a + kPi / 2; });
  EXPECT_EQ(r.overall.verdict, TurnVerdict::kConsistent);
}

TEST(TurnConsistency, ScrambledBearingsDoNotFollowTheTurns) {
  // What a permuted order does to a square (bearings folded onto a few
  // directions, varying with the true one only weakly).
  const TurnConsistencyReport r =
      RunDrive(Drive{}, [](double a) { return 0.8 * std::sin(3.0 * a) + (a > 0 ? 2.0 : -1.0); });
  EXPECT_EQ(r.overall.verdict, TurnVerdict::kInconsistent);
  EXPECT_NE(std::string(LikelyCause(r.overall.verdict)).find("antenna order"), std::string::npos);
}

TEST(TurnConsistency, HalfTheTurnIsTheWrongAmount) {
  const TurnConsistencyReport r = RunDrive(Drive{}, [](double a) { return 0.5 * a; });
  EXPECT_EQ(r.overall.verdict, TurnVerdict::kWrongAmount);
  EXPECT_NEAR(r.overall.median_ratio, 0.5, 0.1);
}

TEST(TurnConsistency, AnUpsideDownMountPassesOnlyWhenConfigured) {
  Drive d;
  const Eigen::Matrix3d roll_pi =
      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_EQ(RunDrive(d, [](double a) { return a; }, Eigen::Matrix3d::Identity(), true).overall.verdict,
            TurnVerdict::kMovesWithYaw);
  EXPECT_EQ(RunDrive(d, [](double a) { return a; }, roll_pi, true).overall.verdict,
            TurnVerdict::kConsistent);
}

TEST(TurnConsistency, NoVerdictWithoutTurnsOrForAmbiguousBearings) {
  Drive straight;
  straight.turn_amplitude_rad = 0.0;
  const TurnConsistencyReport r = RunDrive(straight, [](double a) { return a; });
  EXPECT_EQ(r.overall.verdict, TurnVerdict::kNotEnoughTurns);
  EXPECT_LT(r.overall.turns, 8);

  Drive linear;
  linear.ambiguous = true;
  const TurnConsistencyReport l = RunDrive(linear, [](double a) { return a; });
  EXPECT_EQ(l.overall.turns, 0);
  EXPECT_GT(l.ambiguous_bearings_skipped, 1000u);
}

TEST(TurnConsistency, DrivingPastApsFastIsNotCountedAsTurns) {
  // 2 m/s: a 4-s turn moves 8 m, beyond max_translation_m: no turn compared.
  Drive fast;
  fast.speed_mps = 2.0;
  EXPECT_EQ(RunDrive(fast, [](double a) { return a; }).overall.turns, 0);
}

TEST(TurnConsistency, MemoryStaysBoundedWithManyAps) {
  TurnConsistencyOptions o;
  o.max_aps = 16;
  TurnConsistency check(o);
  for (int i = 0; i < 1000; ++i) {
    OdometrySample s;
    s.t_ns = i * 10'000'000LL;
    check.AddOdometry(s);
    BearingMeasurement b;
    b.t_ns = s.t_ns;
    b.ap_id = "ap" + std::to_string(i);
    check.AddBearing(b);
  }
  EXPECT_LE(check.Report().aps.size(), 16u);
}

TEST(TurnConsistency, ExtremeTimesAndAFloodOfOdometryAreHarmless) {
  TurnConsistency check;
  for (int64_t t : {std::numeric_limits<int64_t>::min(), int64_t{0},
                    std::numeric_limits<int64_t>::max()}) {
    OdometrySample s;
    s.t_ns = t;
    check.AddOdometry(s);
    BearingMeasurement b;
    b.t_ns = t;
    b.ap_id = "x";
    check.AddBearing(b);
  }
  // Samples 1 ns apart: the history is capped by count, not only by time.
  TurnConsistency flood;
  for (int64_t i = 0; i < 100000; ++i) {
    OdometrySample s;
    s.t_ns = i;
    s.odom_T_body.linear() =
        Eigen::AngleAxisd(1e-4 * static_cast<double>(i), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    flood.AddOdometry(s);
  }
  BearingMeasurement b;
  b.t_ns = 99999;
  b.ap_id = "y";
  flood.AddBearing(b);
  EXPECT_EQ(flood.Report().overall.turns, 0);
  EXPECT_LE(flood.odometry_history(), 8192u + 1);
}

}  // namespace
}  // namespace viwid::est
