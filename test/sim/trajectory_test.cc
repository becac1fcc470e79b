// Paths: drivable (bounded speed and turn rate, continuous), inside the floor,
// clear of walls, deterministic by seed, with revisits.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <utility>

#include "viwid/sim/scenario.h"

namespace viwid::sim {
namespace {

constexpr int64_t kStart = 1'000'000'000'000;

Trajectory OfficePath(uint64_t seed, double duration_s = 1380.0) {
  return GeneratePath(MakeOfficeFloorPlan(FloorSpec{}), PathSpec{}, duration_s, kStart, seed);
}

TEST(TrajectoryTest, StraightRampsAndStops) {
  PathSpec spec;
  spec.pause_probability = 0.0;
  spec.spin_probability = 0.0;
  const Trajectory t = BuildTrajectory({{0, 0}, {10, 0}}, spec, kStart, 1);
  EXPECT_NEAR(t.length_m(), 10.0, 1e-9);
  // 10 m at 0.3 m/s with 1.2 s ramps at both ends: 10/0.3 + 1.2.
  EXPECT_NEAR(t.duration_s(), 10.0 / 0.3 + 0.3 / 0.25, 1e-9);
  EXPECT_NEAR(t.StateAt(kStart).x(), 0.0, 1e-12);
  EXPECT_NEAR(t.StateAt(kStart + 1'000'000'000'000).x(), 10.0, 1e-9);  // clamped at the end
}

TEST(TrajectoryTest, SharpCornerRotatesInPlaceModerateCornerArcs) {
  PathSpec spec;
  spec.pause_probability = 0.0;
  spec.spin_probability = 0.0;
  const Trajectory sharp = BuildTrajectory({{0, 0}, {5, 0}, {0, 0.5}}, spec, kStart, 1);
  bool rotates = false;
  for (const auto& s : sharp.segments()) rotates |= s.kind == TrajectorySegment::Kind::kRotate;
  EXPECT_TRUE(rotates);
  const Trajectory corner = BuildTrajectory({{0, 0}, {5, 0}, {5, 5}}, spec, kStart, 1);
  bool arcs = false;
  for (const auto& s : corner.segments()) arcs |= s.kind == TrajectorySegment::Kind::kArc;
  EXPECT_TRUE(arcs);
  const Eigen::Vector3d end =
      corner.StateAt(kStart + static_cast<int64_t>(corner.duration_s() * 1e9));
  EXPECT_NEAR(end.x(), 5.0, 1e-9);
  EXPECT_NEAR(end.y(), 5.0, 1e-9);
  EXPECT_NEAR(std::remainder(end.z() - M_PI / 2, 2 * M_PI), 0.0, 1e-9);
}

TEST(TrajectoryTest, OfficePathIsDrivable) {
  const Trajectory t = OfficePath(7);
  ASSERT_GE(t.duration_s(), 1380.0);
  const double dt = 0.05;
  const int64_t step = 50'000'000;
  Eigen::Vector3d prev = t.StateAt(kStart);
  for (int64_t ns = kStart + step; ns <= kStart + static_cast<int64_t>(1380e9); ns += step) {
    const Eigen::Vector3d s = t.StateAt(ns);
    const double speed = (s.head<2>() - prev.head<2>()).norm() / dt;
    const double yaw_rate = std::abs(std::remainder(s.z() - prev.z(), 2 * M_PI)) / dt;
    ASSERT_LE(speed, 0.3 + 1e-6) << "at " << (ns - kStart) * 1e-9 << " s";
    ASSERT_LE(yaw_rate, 1.0 + 1e-6) << "at " << (ns - kStart) * 1e-9 << " s";
    // Unicycle: motion along the heading (no sideways slip), up to the chord of arcs.
    if (speed > 0.05) {
      const Eigen::Vector2d d = (s.head<2>() - prev.head<2>()).normalized();
      const double mid_yaw = prev.z() + 0.5 * std::remainder(s.z() - prev.z(), 2 * M_PI);
      EXPECT_GT(d.dot(Eigen::Vector2d(std::cos(mid_yaw), std::sin(mid_yaw))), 0.999);
    }
    prev = s;
  }
}

TEST(TrajectoryTest, OfficePathStaysInsideAndClearOfWalls) {
  const FloorPlan floor = MakeOfficeFloorPlan(FloorSpec{});
  const Trajectory t = OfficePath(3);
  Eigen::Vector2d prev = t.StateAt(kStart).head<2>();
  for (int64_t ns = kStart; ns <= kStart + static_cast<int64_t>(1380e9); ns += 100'000'000) {
    const Eigen::Vector2d p = t.StateAt(ns).head<2>();
    ASSERT_TRUE(floor.Contains(p, 1.0)) << p.transpose();
    ASSERT_EQ(floor.CountInteriorWallsCrossed(prev, p), 0) << p.transpose();
    prev = p;
  }
}

TEST(TrajectoryTest, OfficePathLengthLoopsAndRevisits) {
  const Trajectory t = OfficePath(1);
  const double length_23min = [&] {
    double len = 0;
    Eigen::Vector2d prev = t.StateAt(kStart).head<2>();
    for (int64_t ns = kStart; ns <= kStart + static_cast<int64_t>(1380e9); ns += 100'000'000) {
      const Eigen::Vector2d p = t.StateAt(ns).head<2>();
      len += (p - prev).norm();
      prev = p;
    }
    return len;
  }();
  // The paper's data set: ~400 m in ~23 min.
  EXPECT_GT(length_23min, 330.0);
  EXPECT_LT(length_23min, 420.0);
  // Revisits: the robot comes back within 1 m of where it was at least 60 s
  // earlier, many times; and it covers most of the 1 m cells of the corridors.
  int revisits = 0;
  std::set<std::pair<int, int>> cells;
  for (int64_t a = kStart; a < kStart + static_cast<int64_t>(1380e9); a += 10'000'000'000) {
    const Eigen::Vector2d pa = t.StateAt(a).head<2>();
    cells.insert({static_cast<int>(pa.x()), static_cast<int>(pa.y())});
    for (int64_t b = kStart; b + 60'000'000'000 < a; b += 10'000'000'000) {
      if ((t.StateAt(b).head<2>() - pa).norm() < 1.0) {
        ++revisits;
        break;
      }
    }
  }
  EXPECT_GT(revisits, 30);
  EXPECT_GT(cells.size(), 60u);
}

TEST(TrajectoryTest, DeterministicBySeed) {
  const Trajectory a = OfficePath(5, 300), b = OfficePath(5, 300), c = OfficePath(6, 300);
  bool differs = false;
  for (int64_t ns = kStart; ns <= kStart + 300'000'000'000; ns += 1'000'000'000) {
    ASSERT_EQ(a.StateAt(ns), b.StateAt(ns));
    differs |= (a.StateAt(ns) - c.StateAt(ns)).norm() > 1e-3;
  }
  EXPECT_TRUE(differs);
}

TEST(TrajectoryTest, RectangleLoopLaps) {
  PathSpec spec;
  spec.kind = PathKind::kRectangleLoop;
  const FloorPlan floor = MakeOfficeFloorPlan(FloorSpec{});
  const Trajectory t = GeneratePath(floor, spec, 600, kStart, 1);
  EXPECT_GE(t.duration_s(), 600.0);
  for (int64_t ns = kStart; ns <= kStart + 600'000'000'000; ns += 1'000'000'000) {
    const Eigen::Vector2d p = t.StateAt(ns).head<2>();
    // On the outer corridor ring: near one of its four lines.
    const double d = std::min({std::abs(p.x() - 1.5), std::abs(p.x() - 18.5), std::abs(p.y() - 1.5),
                               std::abs(p.y() - 23.5)});
    EXPECT_LT(d, 0.5);
  }
}

TEST(TrajectoryTest, RejectsBadInput) {
  PathSpec spec;
  EXPECT_THROW(BuildTrajectory({{0, 0}}, spec, kStart, 1), std::invalid_argument);
  EXPECT_THROW(BuildTrajectory({{0, 0}, {0, 0}}, spec, kStart, 1), std::invalid_argument);
  spec.speed_mps = 0.0;
  EXPECT_THROW(BuildTrajectory({{0, 0}, {1, 0}}, spec, kStart, 1), std::invalid_argument);
}

}  // namespace
}  // namespace viwid::sim
