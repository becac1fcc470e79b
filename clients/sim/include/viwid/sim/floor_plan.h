// The floor of a simulated building: outer walls, corridors, rooms with doors,
// and the waypoint graph the path generator walks on. Walls are 2D segments
// (full height); they attenuate RSSI, make bearings worse, and act as
// reflectors (image sources) for the CSI mode.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace viwid::sim {

struct FloorSpec {
  double width_m = 20.0;  // x extent
  double depth_m = 25.0;  // y extent
  double corridor_width_m = 2.0;
  double corridor_offset_m = 1.5;  // outer corridors' centre lines from the outer walls
  double block_spacing_m = 10.0;   // target distance between parallel corridors
  double door_width_m = 1.0;
  bool interior_walls = true;  // false: one open hall (corridor graph only)
};

struct FloorWall {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  bool exterior = false;
};

enum class FloorNodeKind { kJunction, kCorridor, kDoorOutside, kDoorInside, kRoom };

struct FloorNode {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  FloorNodeKind kind = FloorNodeKind::kJunction;
  int room = -1;  // room index for door/room nodes
};

struct FloorPlan {
  double width_m = 0.0;
  double depth_m = 0.0;
  std::vector<FloorWall> walls;
  std::vector<FloorNode> nodes;
  std::vector<std::vector<int>> adjacency;  // undirected graph over nodes
  std::vector<double> corridor_x;           // centre lines of the corridors
  std::vector<double> corridor_y;
  int num_rooms = 0;

  // Interior walls the segment a-b crosses (exterior walls are not counted).
  int CountInteriorWallsCrossed(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // Inside the outer walls with at least `margin` clearance.
  bool Contains(const Eigen::Vector2d& p, double margin = 0.0) const;
  // First-order image sources of `source` seen from `receiver`: the mirror of
  // the source in each wall (exterior and interior) whose specular point lies
  // on the wall segment. Occlusion of the reflected path is not checked. z is
  // kept (walls are vertical).
  std::vector<Eigen::Vector3d> ImageSources(const Eigen::Vector3d& source,
                                            const Eigen::Vector3d& receiver) const;
  // The same for one wall (index into walls): false if that wall gives no
  // specular reflection between source and receiver.
  bool ImageSourceInWall(size_t wall, const Eigen::Vector3d& source,
                         const Eigen::Vector3d& receiver, Eigen::Vector3d* image) const;
};

// Builds an office: corridors on a grid (centre lines corridor_offset_m from
// the outer walls, about block_spacing_m apart), the blocks between them split
// into two rooms each with a door to a corridor. Throws std::invalid_argument
// if the floor is too small for one corridor ring.
FloorPlan MakeOfficeFloorPlan(const FloorSpec& spec);

}  // namespace viwid::sim
