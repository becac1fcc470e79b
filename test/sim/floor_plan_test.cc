// The office floor plan: corridors, rooms, doors, wall crossings, image sources.
#include "viwid/sim/floor_plan.h"

#include <gtest/gtest.h>

#include <limits>
#include <queue>

namespace viwid::sim {
namespace {

TEST(FloorPlanTest, OfficeHasCorridorGridAndRooms) {
  const FloorPlan f = MakeOfficeFloorPlan(FloorSpec{});
  EXPECT_EQ(f.corridor_x, (std::vector<double>{1.5, 10.0, 18.5}));
  EXPECT_EQ(f.corridor_y, (std::vector<double>{1.5, 12.5, 23.5}));
  EXPECT_EQ(f.num_rooms, 8);  // 4 blocks, 2 rooms each
  for (const FloorNode& n : f.nodes) EXPECT_TRUE(f.Contains(n.position, 1.0));
}

TEST(FloorPlanTest, GraphIsConnected) {
  const FloorPlan f = MakeOfficeFloorPlan(FloorSpec{});
  std::vector<bool> seen(f.nodes.size(), false);
  std::queue<int> q;
  q.push(0);
  seen[0] = true;
  while (!q.empty()) {
    const int n = q.front();
    q.pop();
    for (int m : f.adjacency[static_cast<size_t>(n)]) {
      if (!seen[static_cast<size_t>(m)]) {
        seen[static_cast<size_t>(m)] = true;
        q.push(m);
      }
    }
  }
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_TRUE(seen[i]) << "node " << i;
}

TEST(FloorPlanTest, EveryGraphEdgeIsFreeOfWalls) {
  // The robot drives along graph edges: none may pass through a wall (doors
  // are gaps).
  const FloorPlan f = MakeOfficeFloorPlan(FloorSpec{});
  for (size_t a = 0; a < f.nodes.size(); ++a) {
    for (int b : f.adjacency[a]) {
      EXPECT_EQ(f.CountInteriorWallsCrossed(f.nodes[a].position,
                                            f.nodes[static_cast<size_t>(b)].position),
                0)
          << a << " -> " << b;
    }
  }
}

TEST(FloorPlanTest, WallCrossingsCountRoomWalls) {
  const FloorPlan f = MakeOfficeFloorPlan(FloorSpec{});
  // Along the middle corridor: nothing in the way.
  EXPECT_EQ(f.CountInteriorWallsCrossed({2, 12.5}, {18, 12.5}), 0);
  // From the west corridor straight east through the lower-left block at
  // y = 5 (rooms span x 2.5..9, 11..17.5): two rooms, four walls.
  EXPECT_EQ(f.CountInteriorWallsCrossed({1.5, 5}, {18.5, 5}), 4);
  // Into one room through its side wall.
  EXPECT_EQ(f.CountInteriorWallsCrossed({1.5, 5}, {5, 5}), 1);
}

TEST(FloorPlanTest, ImageSourceIsTheMirrorInTheWall) {
  const FloorPlan f = MakeOfficeFloorPlan(FloorSpec{});
  // West exterior wall is x = 0: source (1, 5) mirrors to (-1, 5).
  bool found = false;
  for (const Eigen::Vector3d& im : f.ImageSources({1.0, 5.0, 2.5}, {1.5, 8.0, 0.4})) {
    if (std::abs(im.x() + 1.0) < 1e-9 && std::abs(im.y() - 5.0) < 1e-9) {
      found = true;
      EXPECT_DOUBLE_EQ(im.z(), 2.5);
    }
  }
  EXPECT_TRUE(found);
  // Source and receiver on opposite sides of a wall: that wall does not reflect.
  Eigen::Vector3d im;
  for (size_t w = 0; w < f.walls.size(); ++w) {
    if (f.walls[w].exterior) continue;
    const Eigen::Vector2d mid = 0.5 * (f.walls[w].a + f.walls[w].b);
    const Eigen::Vector2d d = (f.walls[w].b - f.walls[w].a).normalized();
    const Eigen::Vector2d n(-d.y(), d.x());
    const Eigen::Vector2d s = mid + 0.5 * n, r = mid - 0.5 * n;
    EXPECT_FALSE(f.ImageSourceInWall(w, {s.x(), s.y(), 2.5}, {r.x(), r.y(), 0.4}, &im));
  }
}

TEST(FloorPlanTest, RejectsTooSmallFloor) {
  FloorSpec s;
  s.width_m = 3.0;
  EXPECT_THROW(MakeOfficeFloorPlan(s), std::invalid_argument);
}

TEST(FloorPlanTest, RejectsAFloorTooLargeToBuild) {
  FloorSpec s;
  s.width_m = 1e12;  // would be 1e11 corridor lines
  EXPECT_THROW(MakeOfficeFloorPlan(s), std::invalid_argument);
  s.width_m = 20.0;
  s.depth_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(MakeOfficeFloorPlan(s), std::invalid_argument);
  s.depth_m = 1000.0;  // the largest allowed still builds
  EXPECT_GT(MakeOfficeFloorPlan(s).walls.size(), 4u);
}

TEST(FloorPlanTest, OpenHallHasNoInteriorWalls) {
  FloorSpec s;
  s.interior_walls = false;
  const FloorPlan f = MakeOfficeFloorPlan(s);
  EXPECT_EQ(f.num_rooms, 0);
  EXPECT_EQ(f.CountInteriorWallsCrossed({1, 1}, {19, 24}), 0);
}

}  // namespace
}  // namespace viwid::sim
