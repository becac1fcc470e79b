#include "viwid/csi/array_geometry.h"

#include <cmath>

#include <gtest/gtest.h>

#include "viwid/csi/subcarriers.h"

namespace viwid::csi {
namespace {

TEST(ArrayGeometry, SquareOrderIsCounterClockwiseFromPlusPlus) {
  const ArrayGeometry a = ArrayGeometry::Square19mm();
  ASSERT_EQ(a.num_antennas(), 4);
  const double h = 0.0095;
  const Eigen::Vector2d expected[4] = {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
  for (int m = 0; m < 4; ++m) EXPECT_NEAR((a.positions()[m] - expected[m]).norm(), 0.0, 1e-12) << m;
  EXPECT_FALSE(a.front_back_ambiguous());
  EXPECT_NEAR(a.search_half_width_rad(), kPi, 1e-12);
}

TEST(ArrayGeometry, LinearAlongYWithBroadsidePlusX) {
  const auto a = ArrayGeometry::UniformLinearHalfWavelength(4, 42);
  ASSERT_TRUE(a);
  const double d = 0.5 * kSpeedOfLight / 5210e6;
  for (int m = 0; m < 4; ++m) {
    EXPECT_NEAR(a->positions()[m].x(), 0.0, 1e-12);
    EXPECT_NEAR(a->positions()[m].y(), (m - 1.5) * d, 1e-12);
  }
  EXPECT_TRUE(a->front_back_ambiguous());
  EXPECT_NEAR(a->search_center_rad(), 0.0, 1e-12);
  EXPECT_NEAR(a->search_half_width_rad(), kPi / 2, 1e-12);
  EXPECT_NEAR(a->Mirror(0.3), kPi - 0.3, 1e-12);
  EXPECT_NEAR(a->Mirror(kPi / 2), kPi / 2, 1e-12);
  EXPECT_FALSE(ArrayGeometry::UniformLinearHalfWavelength(4, 999));
  EXPECT_FALSE(ArrayGeometry::UniformLinearHalfWavelength(1, 42));
}

TEST(ArrayGeometry, CustomLayouts) {
  std::string error;
  EXPECT_FALSE(ArrayGeometry::Custom({{0, 0}}, &error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(ArrayGeometry::Custom({{0, 0}, {0, 0}}, &error));
  EXPECT_FALSE(ArrayGeometry::Custom({{0, 0}, {NAN, 0}}, &error));
  EXPECT_FALSE(ArrayGeometry::Custom({{0, 0}, {5, 0}}, &error));
  // A triangle is a full-circle array.
  const auto tri = ArrayGeometry::Custom({{0.01, 0}, {-0.005, 0.0087}, {-0.005, -0.0087}});
  ASSERT_TRUE(tri);
  EXPECT_FALSE(tri->front_back_ambiguous());
  // A line along x faces +y.
  const auto line_x = ArrayGeometry::Custom({{-0.02, 0}, {0, 0}, {0.02, 0}});
  ASSERT_TRUE(line_x);
  EXPECT_TRUE(line_x->front_back_ambiguous());
  EXPECT_NEAR(line_x->search_center_rad(), kPi / 2, 1e-9);
  EXPECT_NEAR(line_x->Mirror(1.0), -1.0, 1e-9);
  // A diagonal line faces the +x side.
  const auto diag = ArrayGeometry::Custom({{-0.01, -0.01}, {0.01, 0.01}});
  ASSERT_TRUE(diag);
  EXPECT_NEAR(diag->search_center_rad(), -kPi / 4, 1e-9);
}

TEST(ArrayGeometry, SteeringHasUnitModulusAndThePhysicalSign) {
  const ArrayGeometry a = ArrayGeometry::Square19mm();
  const double lambda = 0.0575;
  const Eigen::VectorXcd v = a.Steering(0.0, lambda);
  for (int m = 0; m < 4; ++m) EXPECT_NEAR(std::abs(v(m)), 1.0, 1e-12);
  // Source along +x: antenna 0 (x = +h) is nearer, so it leads: phase +k h.
  EXPECT_NEAR(std::arg(v(0)), 2 * kPi / lambda * 0.0095, 1e-12);
  EXPECT_NEAR(std::arg(v(1)), -2 * kPi / lambda * 0.0095, 1e-12);
}

TEST(ArrayGeometry, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(0.25), 0.25, 1e-15);
}

TEST(ArrayGeometry, MountingPose) {
  ArrayGeometry a = ArrayGeometry::Square19mm();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() << 0.1, 0.0, 0.3;
  a.set_body_T_array(t);
  EXPECT_NEAR(a.body_T_array().translation().z(), 0.3, 1e-15);
}

}  // namespace
}  // namespace viwid::csi
