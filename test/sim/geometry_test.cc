// Angle helpers and the bearing convention (DESIGN §3): the azimuth of the AP
// in the ARRAY frame, counter-clockwise from the array's +x, of the 3D
// position projected into the array's x-y plane.
#include <gtest/gtest.h>

#include <cmath>

#include "viwid/sim/scenario.h"

namespace viwid::sim {
namespace {

Eigen::Isometry3d Pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

TEST(GeometryTest, WrapAngleRange) {
  EXPECT_DOUBLE_EQ(WrapAngle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(WrapAngle(-M_PI), M_PI);  // (−π, π]: −π maps to π
  EXPECT_NEAR(WrapAngle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(-5 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(0.3 + 20 * M_PI), 0.3, 1e-9);
  for (double a = -20; a < 20; a += 0.37) {
    const double w = WrapAngle(a);
    EXPECT_GT(w, -M_PI);
    EXPECT_LE(w, M_PI);
    EXPECT_NEAR(std::remainder(w - a, 2 * M_PI), 0.0, 1e-9);
  }
}

TEST(GeometryTest, FoldFrontMirrorsTheBackHalf) {
  EXPECT_NEAR(FoldFront(0.4), 0.4, 1e-12);
  EXPECT_NEAR(FoldFront(M_PI - 0.4), 0.4, 1e-12);
  EXPECT_NEAR(FoldFront(-M_PI + 0.4), -0.4, 1e-12);
  EXPECT_NEAR(FoldFront(M_PI), 0.0, 1e-12);
  EXPECT_NEAR(FoldFront(M_PI / 2), M_PI / 2, 1e-12);
}

TEST(GeometryTest, AzimuthAheadLeftBehindRight) {
  const Eigen::Isometry3d array = Pose(1, 2, 0.4, 0.0);
  EXPECT_NEAR(AzimuthInArray(array, {5, 2, 2.7}), 0.0, 1e-12);         // ahead
  EXPECT_NEAR(AzimuthInArray(array, {1, 6, 2.7}), M_PI / 2, 1e-12);    // left
  EXPECT_NEAR(AzimuthInArray(array, {-3, 2, 2.7}), M_PI, 1e-12);       // behind
  EXPECT_NEAR(AzimuthInArray(array, {1, -1, 0.0}), -M_PI / 2, 1e-12);  // right
  // Height never changes the azimuth of a level array.
  EXPECT_NEAR(AzimuthInArray(array, {2, 3, 10.0}), M_PI / 4, 1e-12);
}

TEST(GeometryTest, MountingYawAndBodyYawCompose) {
  // Body at (0,0) facing +y (yaw 90°); array mounted turned left by 30°.
  Eigen::Isometry3d body_T_array = Pose(0.1, 0.0, 0.4, M_PI / 6);
  const Eigen::Isometry3d world_T_array = Pose(0, 0, 0, M_PI / 2) * body_T_array;
  // The array sits at world (0, 0.1); its +x points at world yaw 120°.
  const Eigen::Vector3d ahead_of_array =
      world_T_array.translation() +
      3.0 * Eigen::Vector3d(std::cos(2 * M_PI / 3), std::sin(2 * M_PI / 3), 1.0);
  EXPECT_NEAR(AzimuthInArray(world_T_array, ahead_of_array), 0.0, 1e-12);
  // A point straight ahead of the BODY is 30° to the array's right.
  EXPECT_NEAR(AzimuthInArray(world_T_array, {0, 5, 2.5}), -M_PI / 6, 1e-12);
}

TEST(GeometryTest, TiltedArrayProjectsIntoItsOwnPlane) {
  // Array rolled 90° about x: its y axis points up. A point above it is at +90°.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(AzimuthInArray(T, {0, 0, 3}), M_PI / 2, 1e-12);
}

}  // namespace
}  // namespace viwid::sim
