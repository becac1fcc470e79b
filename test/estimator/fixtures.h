// Tiny deterministic fixtures for the estimator tests (not a simulator: a
// circle or line path, exact or lightly perturbed odometry, bearings with
// chosen errors).
#pragma once

#include <ceres/loss_function.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "viwid/estimator/estimator.h"
#include "viwid/estimator/measurement_model.h"
#include "viwid/estimator/pose.h"
#include "viwid/estimator/problem_builder.h"

namespace viwid::est::testing {

inline Eigen::Isometry3d Planar(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

// Truth pose on a circle of radius r about (cx, cy), counter-clockwise,
// heading along the path, at speed v.
inline Eigen::Isometry3d CirclePose(double t, double r = 4.0, double v = 0.5, double cx = 0.0,
                                    double cy = 0.0) {
  const double a = v * t / r;
  return Planar(cx + r * std::sin(a), cy + r * (1.0 - std::cos(a)) - r, a);
}

// Azimuth of an AP in the array frame for a body pose and mounting.
inline double TrueAzimuth(const Eigen::Isometry3d& world_T_body, const Eigen::Isometry3d& body_T_array,
                          const Eigen::Vector3d& ap) {
  const Eigen::Vector3d p = (world_T_body * body_T_array).inverse() * ap;
  return std::atan2(p.y(), p.x());
}

inline std::string ApName(int i) { return "02:00:00:00:00:0" + std::to_string(i); }

// A ProblemBuilder with everything it refers to, and an empty window and AP
// table to build from (tests of the window problem itself).
struct BuilderParts {
  EstimatorOptions options;
  EstimatorTuning tuning;
  MeasurementModel model{options, tuning};
  std::unique_ptr<ceres::Manifold> manifold = MakePoseManifold();
  ceres::CauchyLoss loss{1.0};
  ProblemBuilder builder{options, tuning, model, manifold.get(), &loss};
  Window window;
  std::vector<ApTrack> aps;
};

}  // namespace viwid::est::testing
