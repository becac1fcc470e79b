// Streaming raw-CSI generation for a simulated run (see csi_stream.h).
#include "viwid/sim/csi_stream.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "viwid/csi/subcarriers.h"
#include "viwid/sim/rng.h"

namespace viwid::sim {
namespace {

csi::ArrayGeometry MakeArray(const SimulatedRun& run, const CsiStreamOptions& o) {
  if (run.config.array.kind == ArrayKind::kSquare) return csi::ArrayGeometry::Square19mm();
  auto linear = csi::ArrayGeometry::UniformLinearHalfWavelength(o.linear_num_antennas, o.channel);
  if (!linear)
    throw std::invalid_argument(
        "csi stream: linear array needs 2..16 antennas and a known channel");
  return *linear;
}

// The rotation of the path's azimuth that turns the true report into the
// simulated one. A linear array's report stands for both branches: its error
// is taken against the reference (the cone angle, which the channel's
// elevation reproduces), and a path behind the array turns the other way.
double InjectedRotation(const SimulatedBearing& b, bool ambiguous) {
  if (!ambiguous) return WrapAngle(b.azimuth_rad - b.true_azimuth_rad);
  const double error = FoldFront(b.azimuth_rad) - b.reference_rad;
  return std::abs(b.true_azimuth_rad) <= M_PI / 2 ? error : -error;
}

}  // namespace

struct CsiStream::ApState {
  int index = 0;
  ChannelSimulator channel;
  ShadowingField shadow;
  Rng timing;
  Rng fading;
  std::mt19937_64 noise;
  int64_t next_ns = 0;
  // (t_ns, rotation) of this AP's bearings, for error injection.
  std::vector<std::pair<int64_t, double>> errors;
  size_t error_i = 0;
  size_t nlos_i = 0;

  ApState(int i, const RadioConfig& radio, const Impairments& imp, const RssiSpec& rssi,
          uint64_t seed)
      : index(i),
        channel(radio, imp),
        shadow(rssi.shadowing_sigma_db, rssi.shadowing_length_m,
               StreamSeed(seed, Stream::kShadowing, i)),
        timing(StreamSeed(seed, Stream::kCsi, i)),
        fading(MixSeed(StreamSeed(seed, Stream::kCsi, i), 1)),
        noise(MixSeed(StreamSeed(seed, Stream::kCsi, i), 2)) {}
};

CsiStream::CsiStream(const SimulatedRun& run, const CsiStreamOptions& options)
    : run_(run), options_(options), array_(MakeArray(run, options)) {
  if (!(options_.packet_rate_hz > 0 && options_.packet_rate_hz <= 10000)) {
    throw std::invalid_argument("csi stream: packet_rate_hz must be in (0, 10000]");
  }
  if (!(options_.packet_jitter >= 0 && options_.packet_jitter < 1)) {
    throw std::invalid_argument("csi stream: packet_jitter must be in [0, 1)");
  }
  const std::optional<double> fc = csi::ChannelCenterFrequencyHz(options_.channel);
  if (!fc) throw std::invalid_argument("csi stream: unknown channel");
  fc_ = *fc;
  end_ns_ = run.truth.empty() ? run.config.start_time_ns : run.truth.back().t_ns;
  for (size_t i = 0; i < run.aps.size(); ++i) {
    RadioConfig radio;
    radio.channel = options_.channel;
    radio.bandwidth = options_.bandwidth;
    radio.num_tx = options_.num_tx;
    radio.transmitter = run.aps[i].id;
    auto ap = std::make_unique<ApState>(static_cast<int>(i), radio, options_.impairments,
                                        run.config.rssi, run.config.seed);
    ap->next_ns = run.config.start_time_ns +
                  static_cast<int64_t>(ap->timing.Uniform(0.0, 1e9 / options_.packet_rate_hz));
    aps_.push_back(std::move(ap));
  }
  if (options_.inject_bearing_errors) {
    const bool ambiguous = run.config.array.kind == ArrayKind::kLinear;
    for (const SimulatedBearing& b : run.bearings) {
      if (b.ap_index >= 0 && static_cast<size_t>(b.ap_index) < aps_.size()) {
        aps_[static_cast<size_t>(b.ap_index)]->errors.emplace_back(b.t_ns,
                                                                   InjectedRotation(b, ambiguous));
      }
    }
  }
}

CsiStream::~CsiStream() = default;

bool CsiStream::Next(csi::CsiPacket* packet, CsiPacketInfo* info) {
  for (;;) {
    ApState* ap = nullptr;
    for (auto& a : aps_) {
      if (a->next_ns <= end_ns_ && (ap == nullptr || a->next_ns < ap->next_ns)) ap = a.get();
    }
    if (ap == nullptr) return false;
    const int64_t t = ap->next_ns;
    const double interval = 1e9 / options_.packet_rate_hz;
    ap->next_ns += static_cast<int64_t>(
        interval * (1.0 + options_.packet_jitter * ap->timing.Uniform(-1.0, 1.0)));
    if (Generate(*ap, t, packet, info)) {
      ++packets_;
      return true;
    }
    ++below_sensitivity_;
  }
}

bool CsiStream::Generate(ApState& ap, int64_t t_ns, csi::CsiPacket* packet, CsiPacketInfo* info) {
  const ScenarioConfig& c = run_.config;
  const SimulatedAp& spec = run_.aps[static_cast<size_t>(ap.index)];
  Eigen::Isometry3d world_T_array = run_.trajectory.PoseAt(t_ns) * run_.body_T_array;
  const Eigen::Vector3d array_pos = world_T_array.translation();
  const int walls =
      run_.floor.CountInteriorWallsCrossed(array_pos.head<2>(), spec.position.head<2>());
  while (ap.nlos_i < spec.nlos.size() && spec.nlos[ap.nlos_i].end_ns < t_ns) ++ap.nlos_i;
  const bool nlos = ap.nlos_i < spec.nlos.size() && spec.nlos[ap.nlos_i].start_ns <= t_ns;
  const double rssi =
      MeanRssiDbm(c.rssi, (spec.position - array_pos).norm(), walls, nlos, c.nlos.extra_loss_db) +
      ap.shadow.At(array_pos.head<2>()) + ap.fading.Normal(options_.fading_sigma_db);
  if (rssi < options_.min_rssi_dbm) return false;

  info->ap_index = ap.index;
  info->true_azimuth_rad = AzimuthInArray(world_T_array, spec.position);
  info->walls_crossed = walls;
  info->nlos = nlos;
  info->injected_error_rad = 0.0;
  // Nearest bearing of this AP in time (both are time-ordered).
  auto& e = ap.errors;
  while (ap.error_i + 1 < e.size() &&
         std::llabs(e[ap.error_i + 1].first - t_ns) <= std::llabs(e[ap.error_i].first - t_ns)) {
    ++ap.error_i;
  }
  if (ap.error_i < e.size() && std::llabs(e[ap.error_i].first - t_ns) <=
                                   static_cast<int64_t>(options_.max_injection_gap_s * 1e9)) {
    info->injected_error_rad = e[ap.error_i].second;
    // Turning the array by −δ moves every arrival direction by +δ.
    world_T_array =
        world_T_array * Eigen::AngleAxisd(-info->injected_error_rad, Eigen::Vector3d::UnitZ());
  }

  Scene scene;
  scene.reflectors =
      BoxRoom(0.0, 0.0, run_.floor.width_m, run_.floor.depth_m, 0.0, options_.ceiling_height_m,
              options_.wall_reflection_amplitude, options_.floor_reflection_amplitude);
  const double transmission = std::pow(10.0, -c.rssi.wall_loss_db / 20.0);
  Eigen::Vector3d image;
  std::vector<std::pair<double, size_t>> reflecting;  // (image distance, wall)
  for (size_t w = 0; w < run_.floor.walls.size(); ++w) {
    const FloorWall& wall = run_.floor.walls[w];
    if (wall.exterior) continue;
    scene.obstacles.push_back({wall.a, wall.b, transmission});
    if (run_.floor.ImageSourceInWall(w, spec.position, array_pos, &image)) {
      reflecting.emplace_back((image - array_pos).norm(), w);
    }
  }
  std::sort(reflecting.begin(), reflecting.end());
  const size_t keep = std::min(reflecting.size(),
                               static_cast<size_t>(std::max(0, options_.max_interior_reflections)));
  for (size_t i = 0; i < keep; ++i) {
    const FloorWall& wall = run_.floor.walls[reflecting[i].second];
    const Eigen::Vector2d d = wall.b - wall.a;
    Reflector r;
    r.point = Eigen::Vector3d(wall.a.x(), wall.a.y(), 0.0);
    r.normal = Eigen::Vector3d(-d.y(), d.x(), 0.0);
    r.amplitude = options_.wall_reflection_amplitude;
    scene.reflectors.push_back(r);
  }
  PathSet paths = GeometricPaths(array_, world_T_array, spec.position, scene, fc_);
  if (nlos) {
    const int direct = paths.DirectIndex();
    if (direct >= 0)
      paths.paths[static_cast<size_t>(direct)].gain *= std::pow(10.0, -c.nlos.extra_loss_db / 20.0);
  }
  info->num_paths = static_cast<int>(paths.paths.size());
  info->snr_db = rssi - options_.noise_floor_dbm;
  *packet = ap.channel.Packet(array_, paths, info->snr_db, t_ns, ap.noise);
  packet->rssi_dbm = rssi;
  return true;
}

uint64_t StreamCsi(const SimulatedRun& run, const CsiStreamOptions& options,
                   const std::function<bool(const csi::CsiPacket&, const CsiPacketInfo&)>& emit) {
  CsiStream stream(run, options);
  csi::CsiPacket packet;
  CsiPacketInfo info;
  uint64_t n = 0;
  while (stream.Next(&packet, &info)) {
    ++n;
    if (!emit(packet, info)) break;
  }
  return n;
}

}  // namespace viwid::sim
