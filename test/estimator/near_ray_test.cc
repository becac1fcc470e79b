// A bearing taken from under an AP (MeasurementModel::TooCloseForABearing):
// its azimuth is undefined there and its Jacobian grows as 1/range, so a
// fixed ray whose origin sits next to the AP pins the AP onto that origin.
// The window's problem must leave such a ray out, and the newest pose's
// covariance must stay computable.
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "fixtures.h"
#include "viwid/estimator/measurement_model.h"
#include "viwid/estimator/problem_builder.h"

namespace viwid::est {
namespace {

using testing::Planar;

constexpr double kApX = 5.0, kApY = 0.0, kApZ = 2.5;

// A ray from (x, y) towards the true AP at (kApX, kApY), or pointing
// `azimuth_rad` (world) when given.
FixedRay RayFrom(double x, double y, double azimuth_rad = NAN) {
  FixedRay r;
  r.world_T_array = Planar(x, y, 0.0);
  r.azimuth_rad = std::isnan(azimuth_rad) ? std::atan2(kApY - y, kApX - x) : azimuth_rad;
  r.sigma_rad = 0.17;
  return r;
}

struct Fixture : testing::BuilderParts {
  Fixture() {
    options.ap_bias_sigma_rad = 0.0;  // the AP block alone carries the rays
    Keyframe kf;
    kf.id = 1;
    kf.t_ns = 1'000'000'000;
    kf.x = ToPoseBlock(Planar(0.0, 0.0, 0.0));
    window.keyframes.push_back(kf);
    window.anchor_keyframe_id = kf.id;
    window.anchor_pose = Planar(0.0, 0.0, 0.0);
    ApTrack ap;
    ap.id = testing::ApName(1);
    ap.state = ApState::kActive;
    ap.mature = true;
    ap.x = {kApX, kApY, kApZ};
    // Rays from a circle of radius 5 m about the AP: they agree on it.
    for (int i = 0; i < 8; ++i) {
      const double a = 2.0 * M_PI * i / 8.0;
      ap.fixed_rays.push_back(RayFrom(kApX + 5.0 * std::cos(a), kApY + 5.0 * std::sin(a)));
    }
    aps.push_back(ap);
  }

  int RaysInProblem() {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    builder.Build(&window, &aps, &problem);
    std::vector<ceres::ResidualBlockId> blocks;
    problem.GetResidualBlocksForParameterBlock(aps[0].x.data(), &blocks);
    return static_cast<int>(blocks.size()) - 1;  // less the AP's height prior
  }
};

TEST(NearRay, ARayFromUnderTheApIsLeftOutOfTheProblem) {
  Fixture f;
  EXPECT_EQ(f.RaysInProblem(), 8);
  f.aps[0].fixed_rays.push_back(RayFrom(kApX + 0.1, kApY, 0.0));
  EXPECT_EQ(f.RaysInProblem(), 8) << "a ray 0.1 m from the AP is left out";
  f.aps[0].fixed_rays.back() = RayFrom(kApX + 0.5, kApY);
  EXPECT_EQ(f.RaysInProblem(), 9) << "a ray 0.5 m from the AP counts";
}

// The ray 0.1 m from the AP points away from it: its residual is zero only
// on its own half-line, whose nearest point to the AP is its origin. In the
// problem it would pull the AP there (0.1 m) and make the information on
// the AP explode; left out, the AP stays where the other rays put it and
// the newest pose's covariance is available.
TEST(NearRay, ARayPointingAwayFromTheApNeitherMovesItNorSpoilsTheCovariance) {
  Fixture f;
  f.aps[0].fixed_rays.push_back(RayFrom(kApX + 0.1, kApY, 0.0));
  const SolveReport report = f.builder.Solve(&f.window, &f.aps, 20);
  ASSERT_TRUE(report.ok);
  EXPECT_NEAR(f.aps[0].x[0], kApX, 1e-3);
  EXPECT_NEAR(f.aps[0].x[1], kApY, 1e-3);
  EXPECT_TRUE(report.newest_covariance.has_value());
  EXPECT_FALSE(report.covariance_unavailable);
}

TEST(NearRay, TheGuardIsHorizontal) {
  ApTrack ap;
  ap.x = {kApX, kApY, kApZ};
  EXPECT_TRUE(MeasurementModel::TooCloseForABearing(ap, Planar(kApX + 0.19, kApY, 1.0)));
  EXPECT_FALSE(MeasurementModel::TooCloseForABearing(ap, Planar(kApX, kApY + 0.21, 0.0)));
  // The height difference does not count: an AP 2.5 m overhead is under it.
  Eigen::Isometry3d low = Planar(kApX, kApY, 0.0);
  low.translation().z() = -10.0;
  EXPECT_TRUE(MeasurementModel::TooCloseForABearing(ap, low));
}

}  // namespace
}  // namespace viwid::est
