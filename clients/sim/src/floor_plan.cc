// Office floor plan: corridor grid, rooms with doors, waypoint graph, and the
// wall geometry used for NLOS counting and image-source reflections.
#include "viwid/sim/floor_plan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace viwid::sim {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Proper intersection of segments p0-p1 and q0-q1 (touching counts, parallel
// overlap does not: a wall seen edge-on attenuates nothing).
bool SegmentsIntersect(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& q0, const Eigen::Vector2d& q1) {
  const Eigen::Vector2d r = p1 - p0, s = q1 - q0;
  const double denom = Cross(r, s);
  if (std::abs(denom) < 1e-12) return false;
  const Eigen::Vector2d qp = q0 - p0;
  const double t = Cross(qp, s) / denom;
  const double u = Cross(qp, r) / denom;
  return t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0;
}

// Lines of corridor centres: offset from both outer walls, about `spacing`
// apart.
std::vector<double> CorridorLines(double extent, double offset, double spacing) {
  const double span = extent - 2.0 * offset;
  const int n = std::max(1, static_cast<int>(std::lround(span / spacing)));
  std::vector<double> lines;
  for (int i = 0; i <= n; ++i) lines.push_back(offset + span * i / n);
  return lines;
}

class Builder {
 public:
  explicit Builder(FloorPlan* plan) : plan_(plan) {}

  int AddNode(const Eigen::Vector2d& p, FloorNodeKind kind, int room = -1) {
    plan_->nodes.push_back({p, kind, room});
    plan_->adjacency.emplace_back();
    return static_cast<int>(plan_->nodes.size()) - 1;
  }
  void Connect(int a, int b) {
    if (a == b) return;
    auto& na = plan_->adjacency[a];
    if (std::find(na.begin(), na.end(), b) != na.end()) return;
    na.push_back(b);
    plan_->adjacency[b].push_back(a);
  }
  void AddWall(const Eigen::Vector2d& a, const Eigen::Vector2d& b, bool exterior = false) {
    if ((b - a).norm() > 1e-6) plan_->walls.push_back({a, b, exterior});
  }
  // Wall a-b with an optional door gap centred at `door` (a point on the wall).
  void AddWallWithDoor(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       const Eigen::Vector2d* door, double door_width) {
    if (door == nullptr) {
      AddWall(a, b);
      return;
    }
    const Eigen::Vector2d dir = (b - a).normalized();
    AddWall(a, *door - 0.5 * door_width * dir);
    AddWall(*door + 0.5 * door_width * dir, b);
  }

 private:
  FloorPlan* plan_;
};

struct Room {
  Eigen::Vector2d lo, hi;  // axis-aligned box
  Eigen::Vector2d door;    // on the room's boundary
  Eigen::Vector2d inward;  // unit normal into the room at the door
  bool door_on_horizontal_corridor = true;
  double corridor_line = 0.0;
};

}  // namespace

int FloorPlan::CountInteriorWallsCrossed(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  int n = 0;
  for (const FloorWall& w : walls) {
    if (!w.exterior && SegmentsIntersect(a, b, w.a, w.b)) ++n;
  }
  return n;
}

bool FloorPlan::Contains(const Eigen::Vector2d& p, double margin) const {
  return p.x() >= margin && p.x() <= width_m - margin && p.y() >= margin &&
         p.y() <= depth_m - margin;
}

bool FloorPlan::ImageSourceInWall(size_t wall, const Eigen::Vector3d& source,
                                  const Eigen::Vector3d& receiver, Eigen::Vector3d* image) const {
  if (wall >= walls.size()) return false;
  const FloorWall& w = walls[wall];
  const Eigen::Vector2d s = source.head<2>(), r = receiver.head<2>();
  const Eigen::Vector2d d = w.b - w.a;
  const double len2 = d.squaredNorm();
  if (len2 < 1e-12) return false;
  const Eigen::Vector2d n(-d.y(), d.x());
  const double side_s = n.dot(s - w.a), side_r = n.dot(r - w.a);
  // A reflection needs source and receiver on the same side of the wall.
  if (side_s * side_r <= 0.0) return false;
  const Eigen::Vector2d im = s - 2.0 * side_s / len2 * n;
  // Specular point: where receiver -> image crosses the wall segment.
  const Eigen::Vector2d ri = im - r;
  const double denom = Cross(ri, d);
  if (std::abs(denom) < 1e-12) return false;
  const Eigen::Vector2d ar = w.a - r;
  const double t = Cross(ar, d) / denom;   // along receiver -> image
  const double u = Cross(ar, ri) / denom;  // along the wall
  if (u < 0.0 || u > 1.0 || t <= 0.0 || t >= 1.0) return false;
  *image = Eigen::Vector3d(im.x(), im.y(), source.z());
  return true;
}

std::vector<Eigen::Vector3d> FloorPlan::ImageSources(const Eigen::Vector3d& source,
                                                     const Eigen::Vector3d& receiver) const {
  std::vector<Eigen::Vector3d> images;
  Eigen::Vector3d im;
  for (size_t i = 0; i < walls.size(); ++i) {
    if (ImageSourceInWall(i, source, receiver, &im)) images.push_back(im);
  }
  return images;
}

FloorPlan MakeOfficeFloorPlan(const FloorSpec& spec) {
  const double c = spec.corridor_width_m;
  const double min_extent = 2.0 * spec.corridor_offset_m + c + 1.0;
  // The corridor grid grows with the floor: bound it (a 1 km floor is
  // already 100 x 100 blocks of 10 m) so that a typo cannot allocate
  // without limit.
  constexpr double kMaxExtent = 1000.0;
  if (!(spec.width_m <= kMaxExtent && spec.depth_m <= kMaxExtent)) {
    throw std::invalid_argument("floor: width and depth must be at most " +
                                std::to_string(static_cast<int>(kMaxExtent)) + " m");
  }
  if (!(spec.width_m >= min_extent && spec.depth_m >= min_extent) || !(c > 0.0) ||
      !(spec.corridor_offset_m >= 0.5 * c) || !(spec.block_spacing_m > c)) {
    throw std::invalid_argument(
        "floor: width/depth must be >= " + std::to_string(min_extent) +
        " m, corridor_width > 0, corridor_offset >= corridor_width/2, block_spacing > "
        "corridor_width");
  }
  FloorPlan plan;
  plan.width_m = spec.width_m;
  plan.depth_m = spec.depth_m;
  plan.corridor_x = CorridorLines(spec.width_m, spec.corridor_offset_m, spec.block_spacing_m);
  plan.corridor_y = CorridorLines(spec.depth_m, spec.corridor_offset_m, spec.block_spacing_m);
  Builder b(&plan);
  const double W = spec.width_m, D = spec.depth_m;
  b.AddWall({0, 0}, {W, 0}, true);
  b.AddWall({W, 0}, {W, D}, true);
  b.AddWall({W, D}, {0, D}, true);
  b.AddWall({0, D}, {0, 0}, true);

  const auto& cx = plan.corridor_x;
  const auto& cy = plan.corridor_y;
  // Junctions, then per corridor line the nodes lying on it (sorted later).
  std::vector<std::vector<int>> on_row(cy.size()), on_col(cx.size());
  for (size_t j = 0; j < cy.size(); ++j) {
    for (size_t i = 0; i < cx.size(); ++i) {
      const int n = b.AddNode({cx[i], cy[j]}, FloorNodeKind::kJunction);
      on_row[j].push_back(n);
      on_col[i].push_back(n);
    }
  }

  // Blocks between corridors, each split into two rooms along its longer side;
  // each room's door opens onto the corridor on its far side.
  std::vector<Room> rooms;
  for (size_t j = 0; j + 1 < cy.size(); ++j) {
    for (size_t i = 0; i + 1 < cx.size(); ++i) {
      const Eigen::Vector2d lo(cx[i] + 0.5 * c, cy[j] + 0.5 * c);
      const Eigen::Vector2d hi(cx[i + 1] - 0.5 * c, cy[j + 1] - 0.5 * c);
      const Eigen::Vector2d size = hi - lo;
      if (!spec.interior_walls || size.minCoeff() < 3.0) continue;
      if (size.y() >= size.x()) {
        const double ym = 0.5 * (lo.y() + hi.y());
        rooms.push_back({lo, {hi.x(), ym}, {0.5 * (lo.x() + hi.x()), lo.y()}, {0, 1}, true, cy[j]});
        rooms.push_back(
            {{lo.x(), ym}, hi, {0.5 * (lo.x() + hi.x()), hi.y()}, {0, -1}, true, cy[j + 1]});
      } else {
        const double xm = 0.5 * (lo.x() + hi.x());
        rooms.push_back(
            {lo, {xm, hi.y()}, {lo.x(), 0.5 * (lo.y() + hi.y())}, {1, 0}, false, cx[i]});
        rooms.push_back(
            {{xm, lo.y()}, hi, {hi.x(), 0.5 * (lo.y() + hi.y())}, {-1, 0}, false, cx[i + 1]});
      }
    }
  }
  plan.num_rooms = static_cast<int>(rooms.size());

  for (size_t r = 0; r < rooms.size(); ++r) {
    const Room& room = rooms[r];
    const int ri = static_cast<int>(r);
    // Walls: four edges, the door edge with a gap. The edge opposite the door
    // is the wall between the block's two rooms; only the first room adds it,
    // so that crossing it counts once.
    const Eigen::Vector2d c00 = room.lo, c11 = room.hi;
    const Eigen::Vector2d c10(c11.x(), c00.y()), c01(c00.x(), c11.y());
    const Eigen::Vector2d* door = &room.door;
    const bool first_of_block = (r % 2 == 0);
    auto on_edge = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& e) {
      const Eigen::Vector2d d = e - a;
      return std::abs(Cross(d.normalized(), room.door - a)) < 1e-9;
    };
    const Eigen::Vector2d edges[4][2] = {{c00, c10}, {c10, c11}, {c11, c01}, {c01, c00}};
    for (const auto& e : edges) {
      const bool is_door_edge = on_edge(e[0], e[1]);
      const Eigen::Vector2d mid = 0.5 * (e[0] + e[1]);
      const bool is_split_edge = (mid - room.door).dot(room.inward) > 1e-9 &&
                                 std::abs(Cross(room.inward, e[1] - e[0])) > 1e-9 && !is_door_edge;
      if (is_split_edge && !first_of_block) continue;
      b.AddWallWithDoor(e[0], e[1], is_door_edge ? door : nullptr, spec.door_width_m);
    }
    // Nodes: door outside (on the corridor centre line), door inside, two room points.
    Eigen::Vector2d outside = room.door;
    if (room.door_on_horizontal_corridor) {
      outside.y() = room.corridor_line;
    } else {
      outside.x() = room.corridor_line;
    }
    const int n_out = b.AddNode(outside, FloorNodeKind::kDoorOutside, ri);
    const int n_in = b.AddNode(room.door + 1.0 * room.inward, FloorNodeKind::kDoorInside, ri);
    const Eigen::Vector2d size = room.hi - room.lo;
    const Eigen::Vector2d centre = 0.5 * (room.lo + room.hi);
    Eigen::Vector2d across =
        room.inward.cwiseAbs().x() > 0.5 ? Eigen::Vector2d(0, 1) : Eigen::Vector2d(1, 0);
    const double half_across = 0.5 * across.dot(size);
    const double half_deep = 0.5 * room.inward.cwiseAbs().dot(size);
    const double spread = std::max(0.0, std::min(0.3 * 2.0 * half_across, half_across - 1.0));
    const Eigen::Vector2d deep = centre + room.inward * std::max(0.0, 0.25 * half_deep);
    const int p1 = b.AddNode(deep - spread * across, FloorNodeKind::kRoom, ri);
    const int p2 = b.AddNode(deep + spread * across, FloorNodeKind::kRoom, ri);
    b.Connect(n_out, n_in);
    b.Connect(n_in, p1);
    b.Connect(p1, p2);
    b.Connect(p2, n_in);
    if (room.door_on_horizontal_corridor) {
      const auto it = std::find(cy.begin(), cy.end(), room.corridor_line);
      on_row[static_cast<size_t>(it - cy.begin())].push_back(n_out);
    } else {
      const auto it = std::find(cx.begin(), cx.end(), room.corridor_line);
      on_col[static_cast<size_t>(it - cx.begin())].push_back(n_out);
    }
  }

  // Corridor edges: consecutive nodes along each corridor line.
  auto link_line = [&](std::vector<int>& ids, int axis) {
    std::sort(ids.begin(), ids.end(), [&](int a, int c2) {
      return plan.nodes[a].position[axis] < plan.nodes[c2].position[axis];
    });
    for (size_t k = 0; k + 1 < ids.size(); ++k) b.Connect(ids[k], ids[k + 1]);
  };
  for (auto& row : on_row) link_line(row, 0);
  for (auto& col : on_col) link_line(col, 1);
  return plan;
}

}  // namespace viwid::sim
