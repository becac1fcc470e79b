// Paths on the floor plan: a random walk over the corridor graph that avoids
// immediate reversals and prefers less-travelled corridors (so it covers the
// floor, closes loops and revisits places), with occasional room visits
// (door -> two points in the room -> back out).
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "viwid/sim/floor_plan.h"
#include "viwid/sim/rng.h"
#include "viwid/sim/scenario.h"
#include "viwid/sim/trajectory.h"

namespace viwid::sim {
namespace {

bool IsCorridorNode(const FloorNode& n) {
  return n.kind == FloorNodeKind::kJunction || n.kind == FloorNodeKind::kCorridor ||
         n.kind == FloorNodeKind::kDoorOutside;
}

class GraphWalker {
 public:
  GraphWalker(const FloorPlan& floor, const PathSpec& spec, uint64_t seed)
      : floor_(floor), spec_(spec), rng_(seed) {}

  // Appends waypoints until the polyline is at least `length` long.
  void Extend(double length, std::vector<Eigen::Vector2d>* out) {
    if (out->empty()) {
      current_ = 0;  // the first junction: (corridor_x[0], corridor_y[0])
      previous_ = -1;
      Add(current_, out);
    }
    while (length_ < length) Step(out);
  }

 private:
  void Add(int node, std::vector<Eigen::Vector2d>* out) {
    const Eigen::Vector2d& p = floor_.nodes[node].position;
    if (!out->empty()) length_ += (p - out->back()).norm();
    out->push_back(p);
  }

  void Step(std::vector<Eigen::Vector2d>* out) {
    const FloorNode& here = floor_.nodes[current_];
    if (here.kind == FloorNodeKind::kDoorOutside && came_from_corridor_ &&
        rng_.Bernoulli(spec_.room_visit_probability)) {
      VisitRoom(out);
      came_from_corridor_ = false;  // do not re-enter right away
      return;
    }
    // Corridor neighbours, not going straight back unless it is a dead end.
    std::vector<int> options;
    for (int nb : floor_.adjacency[current_]) {
      if (IsCorridorNode(floor_.nodes[nb]) && nb != previous_) options.push_back(nb);
    }
    if (options.empty()) {
      for (int nb : floor_.adjacency[current_]) {
        if (IsCorridorNode(floor_.nodes[nb])) options.push_back(nb);
      }
    }
    if (options.empty()) throw std::invalid_argument("path: corridor graph has an isolated node");
    // Weight 1 / (1 + traversals)^2: coverage first, revisits follow.
    std::vector<double> weight;
    double total = 0.0;
    for (int nb : options) {
      const double c = static_cast<double>(visits_[Key(current_, nb)]);
      weight.push_back(1.0 / ((1.0 + c) * (1.0 + c)));
      total += weight.back();
    }
    double u = rng_.Uniform() * total;
    size_t pick = 0;
    while (pick + 1 < options.size() && u > weight[pick]) u -= weight[pick++];
    const int next = options[pick];
    ++visits_[Key(current_, next)];
    previous_ = current_;
    current_ = next;
    came_from_corridor_ = true;
    Add(current_, out);
  }

  void VisitRoom(std::vector<Eigen::Vector2d>* out) {
    int inside = -1;
    for (int nb : floor_.adjacency[current_]) {
      if (floor_.nodes[nb].kind == FloorNodeKind::kDoorInside) inside = nb;
    }
    if (inside < 0) return;
    std::vector<int> points;
    for (int nb : floor_.adjacency[inside]) {
      if (floor_.nodes[nb].kind == FloorNodeKind::kRoom) points.push_back(nb);
    }
    if (rng_.Bernoulli(0.5)) std::reverse(points.begin(), points.end());
    Add(inside, out);
    for (int p : points) Add(p, out);
    Add(inside, out);
    Add(current_, out);
    // Leave the door in either direction along the corridor.
    previous_ = -1;
  }

  static std::pair<int, int> Key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

  const FloorPlan& floor_;
  const PathSpec& spec_;
  Rng rng_;
  int current_ = 0;
  int previous_ = -1;
  bool came_from_corridor_ = false;
  double length_ = 0.0;
  std::map<std::pair<int, int>, int> visits_;
};

// Laps of the outer corridor ring, counter-clockwise.
std::vector<Eigen::Vector2d> RectangleLoop(const FloorPlan& floor, double length) {
  const double x0 = floor.corridor_x.front(), x1 = floor.corridor_x.back();
  const double y0 = floor.corridor_y.front(), y1 = floor.corridor_y.back();
  const std::vector<Eigen::Vector2d> ring = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  const double lap = 2.0 * ((x1 - x0) + (y1 - y0));
  std::vector<Eigen::Vector2d> w;
  const int laps = static_cast<int>(std::ceil(length / lap)) + 1;
  for (int l = 0; l < laps; ++l) w.insert(w.end(), ring.begin(), ring.end());
  w.push_back(ring.front());
  return w;
}

}  // namespace

Trajectory GeneratePath(const FloorPlan& floor, const PathSpec& spec, double duration_s,
                        int64_t start_time_ns, uint64_t seed) {
  if (!(duration_s > 0)) throw std::invalid_argument("path: duration must be > 0");
  if (floor.nodes.empty()) throw std::invalid_argument("path: floor plan has no nodes");
  const uint64_t walk_seed = MixSeed(seed, 1), build_seed = MixSeed(seed, 2);
  double length = spec.speed_mps * duration_s + 10.0;
  if (spec.kind == PathKind::kRectangleLoop) {
    for (;;) {
      Trajectory t = BuildTrajectory(RectangleLoop(floor, length), spec, start_time_ns, build_seed);
      if (t.duration_s() >= duration_s) return t;
      length *= 1.5;
    }
  }
  GraphWalker walker(floor, spec, walk_seed);
  std::vector<Eigen::Vector2d> waypoints;
  for (;;) {
    walker.Extend(length, &waypoints);
    Trajectory t = BuildTrajectory(waypoints, spec, start_time_ns, build_seed);
    if (t.duration_s() >= duration_s) return t;
    length += std::max(20.0, spec.speed_mps * (duration_s - t.duration_s()) * 1.2);
  }
}

}  // namespace viwid::sim
