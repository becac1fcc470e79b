// The covariances the smoother publishes count an AP's fixed rays with the
// error their frozen poses share (fixed_ray_information.h), on both paths:
// the APs' (ceres::Covariance on the window problem, ProblemBuilder::
// WithCovariance) and the newest pose's (the solve's live problem).
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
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

const Eigen::Vector3d kAp(5.0, 3.0, 2.5);

// Two keyframes 1 m apart (the first anchored; the odometry between them
// loose in position, tight in heading), the second with one bearing to an
// AP that 40 fixed rays from a circle about it place; every factor agrees
// with the state.
struct Fixture : testing::BuilderParts {
  explicit Fixture(const Eigen::Matrix3d& ray_pose_cov) {
    options.ap_bias_sigma_rad = 0.0;
    Keyframe k1;
    k1.id = 1;
    k1.t_ns = 1'000'000'000;
    k1.x = ToPoseBlock(Planar(0.0, 0.0, 0.0));
    Keyframe k2;
    k2.id = 2;
    k2.t_ns = 2'000'000'000;
    k2.x = ToPoseBlock(Planar(1.0, 0.0, 0.0));
    k2.has_prev = true;
    k2.prev_T_this = Planar(1.0, 0.0, 0.0);
    k2.sqrt_info = (Eigen::Matrix<double, 6, 1>() << 2, 2, 2, 100, 100, 100).finished().asDiagonal();
    RawBearing b;
    b.t_ns = k2.t_ns;
    b.ap = 0;
    b.azimuth_rad = std::atan2(kAp.y(), kAp.x() - 1.0);
    b.sigma_rad = 0.02;
    k2.bearings.push_back(b);
    window.keyframes = {k1, k2};
    window.anchor_keyframe_id = k1.id;
    window.anchor_pose = Planar(0.0, 0.0, 0.0);

    ApTrack ap;
    ap.id = testing::ApName(1);
    ap.index = 0;
    ap.state = ApState::kActive;
    ap.mature = true;
    ap.x = {kAp.x(), kAp.y(), kAp.z()};
    for (int i = 0; i < 40; ++i) {
      const double a = 2.0 * M_PI * i / 40.0;
      FixedRay r;
      r.world_T_array = Planar(kAp.x() + 5.0 * std::cos(a), kAp.y() + 5.0 * std::sin(a), 0.0);
      r.azimuth_rad = a + M_PI;  // towards the AP
      r.sigma_rad = 0.05;
      r.pose_cov = ray_pose_cov;
      ap.fixed_rays.push_back(r);
    }
    aps.push_back(ap);
  }

  // Tangent covariance of one block from ceres::Covariance on the window problem.
  Eigen::MatrixXd WindowCovariance(const double* block, int size) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(size, size);
    EXPECT_TRUE(builder.WithCovariance(&window, &aps, {block}, [&](const ceres::Covariance& cov) {
      EXPECT_TRUE(cov.GetCovarianceBlockInTangentSpace(block, block, c.data()));
    }));
    return c;
  }
};

Eigen::Matrix3d SharedTranslation(double sigma_m) {
  return Eigen::Vector3d(sigma_m * sigma_m, sigma_m * sigma_m, 0.0).asDiagonal();
}

TEST(FixedRayCovariance, TheApsCovarianceIsNoSurerThanThePosesItsRaysCameFrom) {
  Fixture independent(Eigen::Matrix3d::Zero());
  Fixture shared(SharedTranslation(0.3));
  const Eigen::MatrixXd a = independent.WindowCovariance(independent.aps[0].x.data(), 3);
  const Eigen::MatrixXd b = shared.WindowCovariance(shared.aps[0].x.data(), 3);
  // 40 rays at 5 m with σ 0.05 rad claim ~0.06 m as independent.
  EXPECT_LT(a(0, 0), 0.01);
  EXPECT_LT(a(1, 1), 0.01);
  // Their poses' shared 0.3 m stays in the AP's covariance (the window's
  // one bearing, from a loosely held pose, takes little off it).
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(b(i, i) - a(i, i), 0.8 * 0.09) << i;
    EXPECT_LT(b(i, i), 0.09 + a(i, i)) << i;
  }
}

TEST(FixedRayCovariance, TheNewestPoseInheritsItAndBothPathsAgree) {
  Fixture independent(Eigen::Matrix3d::Zero());
  Fixture shared(SharedTranslation(0.3));
  const SolveReport ra = independent.builder.Solve(&independent.window, &independent.aps, 5);
  const SolveReport rb = shared.builder.Solve(&shared.window, &shared.aps, 5);
  ASSERT_TRUE(ra.ok && rb.ok);
  ASSERT_TRUE(ra.newest_covariance.has_value() && rb.newest_covariance.has_value());
  // The live problem's marginal (our Cholesky, the rays replaced by their
  // factor) equals ceres::Covariance on the rebuilt window problem.
  for (Fixture* f : {&independent, &shared}) {
    const Matrix6d live = f == &independent ? *ra.newest_covariance : *rb.newest_covariance;
    const Eigen::MatrixXd window = f->WindowCovariance(f->window.keyframes.back().x.data(), 6);
    EXPECT_LT((live - window).norm(), 1e-6 * window.norm());
  }
  // Across the bearing (to the AP 4 m east, 3 m north of the pose; 0.1 m at
  // 0.02 rad) the pose is known through the AP: the shared 0.3 m reaches it.
  const Eigen::Vector2d across(-3.0 / 5.0, 4.0 / 5.0);
  const double va = across.dot(ra.newest_covariance->topLeftCorner<2, 2>() * across);
  const double vb = across.dot(rb.newest_covariance->topLeftCorner<2, 2>() * across);
  EXPECT_GT(vb, 3.0 * va);
  EXPECT_GT(vb, 0.05);
}

}  // namespace
}  // namespace viwid::est
