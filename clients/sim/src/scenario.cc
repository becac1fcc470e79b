// Simulate(): floor, path, truth, odometry, and per-AP bearing streams with
// RSSI, NLOS stretches and the bearing-error process.
#include "viwid/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "viwid/sim/bearing_model.h"
#include "viwid/sim/odometry_model.h"
#include "viwid/sim/rng.h"
#include "viwid/sim/rssi_model.h"

namespace viwid::sim {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("scenario: " + what);
}

void Validate(const ScenarioConfig& c) {
  Require(std::isfinite(c.duration_s) && c.duration_s > 0, "duration_s must be > 0");
  Require(c.duration_s <= 7 * 24 * 3600.0, "duration_s must be at most a week");
  Require(c.start_time_ns >= 0 && c.start_time_ns <= 4'000'000'000'000'000'000,
          "start_time_ns must be in [0, 4e18]");
  Require(std::isfinite(c.odometry.rate_hz) && c.odometry.rate_hz > 0 && c.odometry.rate_hz <= 1000,
          "odometry.rate_hz must be in (0, 1000]");
  const BearingErrorSpec& b = c.bearing;
  Require(b.update_rate_min_hz > 0 && b.update_rate_max_hz >= b.update_rate_min_hz &&
              b.update_rate_max_hz <= 1000,
          "bearing update rates must satisfy 0 < min <= max <= 1000");
  Require(b.update_jitter >= 0 && b.update_jitter < 1, "bearing.update_jitter must be in [0, 1)");
  Require(b.bad_median_s > 0 && b.bad_max_s > 0, "bad-stretch durations must be > 0");
  Require(c.aps.empty() ? c.num_aps >= 0 && c.num_aps <= 1000 : true,
          "num_aps must be in [0, 1000]");
  Require(c.ap_height_max_m >= c.ap_height_min_m, "ap_height_max_m must be >= ap_height_min_m");
  std::set<std::string> ids;
  for (const ApSpec& ap : c.aps) {
    Require(!ap.id.empty(), "AP ids must not be empty");
    Require(ids.insert(ap.id).second, "duplicate AP id " + ap.id);
    Require(ap.position.allFinite(), "AP " + ap.id + " has a non-finite position");
  }
  Require(c.nlos.rate_per_min >= 0 && c.nlos.median_s > 0, "nlos rate >= 0 and median > 0");
  Require(c.array.body_T_array.matrix().allFinite(), "array mount must be finite");
}

std::string MacId(int i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "02:00:00:00:%02x:%02x", (i + 1) / 256, (i + 1) % 256);
  return buf;
}

// num_aps on a grid of cells over the floor, jittered, at random heights.
std::vector<ApSpec> PlaceAps(const ScenarioConfig& c, uint64_t seed) {
  std::vector<ApSpec> aps;
  if (c.num_aps == 0) return aps;
  Rng rng(seed);
  const double W = c.floor.width_m, D = c.floor.depth_m;
  const int cols = std::max(1, static_cast<int>(std::lround(std::sqrt(c.num_aps * W / D))));
  const int rows = (c.num_aps + cols - 1) / cols;
  for (int i = 0; i < c.num_aps; ++i) {
    const double cw = W / cols, ch = D / rows;
    const double x = (i % cols + 0.5 + rng.Uniform(-0.25, 0.25)) * cw;
    const double y = (i / cols + 0.5 + rng.Uniform(-0.25, 0.25)) * ch;
    aps.push_back({MacId(i),
                   {std::clamp(x, 0.5, W - 0.5), std::clamp(y, 0.5, D - 0.5),
                    rng.Uniform(c.ap_height_min_m, c.ap_height_max_m)}});
  }
  return aps;
}

struct Interval {
  double start, end;
};

std::vector<Interval> NlosIntervals(const NlosSpec& spec, double duration, uint64_t seed) {
  std::vector<Interval> out;
  if (!(spec.rate_per_min > 0)) return out;
  Rng rng(seed);
  double t = rng.Exponential(60.0 / spec.rate_per_min);
  while (t < duration) {
    const double len = rng.LogNormal(spec.median_s, spec.log_sigma);
    out.push_back({t, t + len});
    t += len + rng.Exponential(60.0 / spec.rate_per_min);
  }
  return out;
}

// Bearings of one AP over the run, up to the last truth sample (end_ns).
void SimulateAp(const ScenarioConfig& c, const FloorPlan& floor, const Trajectory& traj,
                int64_t end_ns, int ap_index, SimulatedAp* ap, std::vector<SimulatedBearing>* out) {
  const BearingErrorSpec& spec = c.bearing;
  Rng rng(StreamSeed(c.seed, Stream::kBearing, ap_index));
  ap->update_rate_hz = rng.Uniform(spec.update_rate_min_hz, spec.update_rate_max_hz);
  ap->bias_rad = rng.Sign() * rng.Uniform(spec.bias_min_rad, spec.bias_max_rad);
  BearingErrorProcess process(spec, c.array.kind, ap->bias_rad, ap->mirror_prone, rng.Raw());
  const ShadowingField shadow(c.rssi.shadowing_sigma_db, c.rssi.shadowing_length_m,
                              StreamSeed(c.seed, Stream::kShadowing, ap_index));
  const std::vector<Interval> nlos =
      NlosIntervals(c.nlos, c.duration_s, StreamSeed(c.seed, Stream::kNlos, ap_index));
  for (const Interval& iv : nlos) {
    ap->nlos.push_back({c.start_time_ns + static_cast<int64_t>(std::llround(iv.start * 1e9)),
                        c.start_time_ns + static_cast<int64_t>(std::llround(iv.end * 1e9))});
  }
  Rng fading(StreamSeed(c.seed, Stream::kFading, ap_index));
  const double interval = 1.0 / ap->update_rate_hz;
  size_t nlos_i = 0;
  for (double t = rng.Uniform(0.0, interval); t <= c.duration_s;
       t += interval * (1.0 + spec.update_jitter * rng.Uniform(-1.0, 1.0))) {
    const int64_t t_ns = c.start_time_ns + static_cast<int64_t>(std::llround(t * 1e9));
    if (t_ns > end_ns) break;
    const Eigen::Isometry3d world_T_array = traj.PoseAt(t_ns) * c.array.body_T_array;
    const Eigen::Vector3d array_pos = world_T_array.translation();
    const double truth = AzimuthInArray(world_T_array, ap->position);
    const int walls = floor.CountInteriorWallsCrossed(array_pos.head<2>(), ap->position.head<2>());
    while (nlos_i < nlos.size() && nlos[nlos_i].end < t) ++nlos_i;
    const bool in_nlos = nlos_i < nlos.size() && nlos[nlos_i].start <= t;
    const double factor =
        (in_nlos ? c.nlos.bad_rate_factor : 1.0) * std::pow(c.nlos.wall_bad_rate_factor, walls);
    const int wall = process.Advance(t, factor, [&]() {
      std::vector<std::pair<int, double>> reflections;
      Eigen::Vector3d im;
      for (size_t w = 0; w < floor.walls.size(); ++w) {
        if (floor.ImageSourceInWall(w, ap->position, array_pos, &im)) {
          reflections.emplace_back(static_cast<int>(w),
                                   WrapAngle(AzimuthInArray(world_T_array, im) - truth));
        }
      }
      return reflections;
    });
    double reflection_offset = std::numeric_limits<double>::quiet_NaN();
    Eigen::Vector3d image;
    if (wall >= 0 &&
        floor.ImageSourceInWall(static_cast<size_t>(wall), ap->position, array_pos, &image)) {
      reflection_offset = WrapAngle(AzimuthInArray(world_T_array, image) - truth);
    }
    const bool linear = c.array.kind == ArrayKind::kLinear;
    const double reference = linear ? ConeAngleInArray(world_T_array, ap->position) : truth;
    const BearingErrorProcess::Output e = process.Emit(truth, reference, reflection_offset);
    const double rssi = MeanRssiDbm(c.rssi, (ap->position - array_pos).norm(), walls, in_nlos,
                                    c.nlos.extra_loss_db) +
                        shadow.At(array_pos.head<2>()) + fading.Normal(c.rssi.fading_sigma_db);
    if (rssi < c.rssi.min_report_dbm) continue;
    SimulatedBearing b;
    b.t_ns = t_ns;
    b.ap_index = ap_index;
    b.ap_id = ap->id;
    b.azimuth_rad = e.reported;
    b.rssi_dbm = rssi;
    b.front_back_ambiguous = linear;
    b.true_azimuth_rad = truth;
    b.reference_rad = reference;
    b.error_rad = e.error;
    b.in_bad_stretch = e.bad;
    b.nlos = in_nlos;
    b.walls_crossed = walls;
    b.mirrored = e.mirrored;
    out->push_back(std::move(b));
  }
}

}  // namespace

double WrapAngle(double a) {
  if (!std::isfinite(a)) return a;
  double w = std::fmod(a + M_PI, 2.0 * M_PI);
  if (w <= 0.0) w += 2.0 * M_PI;
  return w - M_PI;
}

double FoldFront(double a) {
  const double w = WrapAngle(a);
  if (w > 0.5 * M_PI) return M_PI - w;
  if (w < -0.5 * M_PI) return -M_PI - w;
  return w;
}

double AzimuthInArray(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& point_world) {
  const Eigen::Vector3d p = world_T_array.inverse() * point_world;
  return WrapAngle(std::atan2(p.y(), p.x()));
}

double ConeAngleInArray(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& point_world) {
  const Eigen::Vector3d p = world_T_array.inverse() * point_world;
  return std::atan2(p.y(), std::hypot(p.x(), p.z()));
}

SimulatedRun Simulate(const ScenarioConfig& config) {
  Validate(config);
  SimulatedRun run;
  run.config = config;
  run.floor = MakeOfficeFloorPlan(config.floor);
  run.body_T_array = config.array.body_T_array;
  run.trajectory = GeneratePath(run.floor, config.path, config.duration_s, config.start_time_ns,
                                StreamSeed(config.seed, Stream::kPath));
  const std::vector<ApSpec> aps = config.aps.empty()
                                      ? PlaceAps(config, StreamSeed(config.seed, Stream::kApLayout))
                                      : config.aps;
  for (const ApSpec& a : aps) run.aps.push_back({a.id, a.position, 0.0, 0.0, false, {}});
  if (config.array.kind == ArrayKind::kLinear && config.bearing.linear_mirror_ap_fraction > 0 &&
      !run.aps.empty()) {
    // ceil(fraction * N) mirror-prone APs, chosen by the seed.
    const size_t n = run.aps.size();
    const size_t prone = std::min(
        n, static_cast<size_t>(std::ceil(config.bearing.linear_mirror_ap_fraction * n - 1e-9)));
    Rng rng(StreamSeed(config.seed, Stream::kApLayout, 1));
    std::vector<size_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = i;
    for (size_t i = n - 1; i > 0; --i)
      std::swap(order[i], order[static_cast<size_t>(rng.Index(static_cast<int>(i + 1)))]);
    for (size_t i = 0; i < prone; ++i) run.aps[order[i]].mirror_prone = true;
  }

  const int64_t step_ns = static_cast<int64_t>(std::llround(1e9 / config.odometry.rate_hz));
  const int64_t end_ns =
      config.start_time_ns + static_cast<int64_t>(std::llround(config.duration_s * 1e9));
  run.truth.reserve(static_cast<size_t>((end_ns - config.start_time_ns) / step_ns + 1));
  for (int64_t t = config.start_time_ns; t <= end_ns; t += step_ns) {
    run.truth.push_back({t, run.trajectory.PoseAt(t)});
  }
  run.odometry =
      SimulateOdometry(run.truth, config.odometry, StreamSeed(config.seed, Stream::kOdometry));

  for (size_t i = 0; i < run.aps.size(); ++i) {
    SimulateAp(config, run.floor, run.trajectory, run.truth.back().t_ns, static_cast<int>(i),
               &run.aps[i], &run.bearings);
  }
  std::stable_sort(
      run.bearings.begin(), run.bearings.end(),
      [](const SimulatedBearing& a, const SimulatedBearing& b) { return a.t_ns < b.t_ns; });
  return run;
}

}  // namespace viwid::sim
