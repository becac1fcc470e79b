#include "viwid/daemon/pipeline.h"

#include <cstdio>
#include <exception>
#include <utility>

#include <glog/logging.h>

#include "viwid/daemon/translate.h"

namespace viwid::daemon {

int64_t SensorTimeNs(const v1::Envelope& e) {
  switch (e.payload_case()) {
    case v1::Envelope::kCsi: return e.csi().timestamp_ns();
    case v1::Envelope::kBearing: return e.bearing().timestamp_ns();
    case v1::Envelope::kOdometry: return e.odometry().timestamp_ns();
    default: return 0;
  }
}

std::unique_ptr<Pipeline> Pipeline::Create(const PipelineOptions& options,
                                           DaemonCounters* counters, std::string* error) {
  std::unique_ptr<Pipeline> p(new Pipeline(options, counters));
  try {
    p->estimator_ = std::make_unique<est::Estimator>(options.estimator);
  } catch (const std::exception& e) {
    *error = std::string("estimator: ") + e.what();
    return nullptr;
  }
  // Build the frontend now when the geometry does not need a channel, so a
  // configuration error shows at start and not at the first packet.
  const bool lazy = options.array.layout == ArraySpec::Layout::kLinear &&
                    options.array.linear_spacing_m <= 0;
  if (!lazy) {
    std::string why;
    auto geometry = BuildArrayGeometry(options.array, 0, &why);
    if (!geometry) {
      *error = why;
      return nullptr;
    }
    try {
      p->frontend_.emplace(options.frontend, *geometry, options.calibration);
    } catch (const std::exception& e) {
      *error = std::string("csi frontend: ") + e.what();
      return nullptr;
    }
  }
  return p;
}

Pipeline::Pipeline(const PipelineOptions& options, DaemonCounters* counters)
    : options_(options),
      counters_(counters),
      ordering_(options.ordering),
      buffer_(options.reorder_capacity),
      turn_check_(est::TurnConsistencyOptions{}, options.array.body_T_array.linear()) {}

Pipeline::~Pipeline() = default;

void Pipeline::Process(v1::Envelope envelope, PipelineOutput* out) {
  switch (envelope.payload_case()) {
    case v1::Envelope::kOdometry:
      ProcessOdometry(envelope, out);
      break;
    case v1::Envelope::kBearing:
      ProcessBuffered(std::move(envelope), "bearing", out);
      break;
    case v1::Envelope::kCsi:
      ProcessBuffered(std::move(envelope), "csi", out);
      break;
    default:
      // The validators keep these out; count rather than trust that.
      counters_->rejected.Add("envelope/not_an_input");
      break;
  }
}

void Pipeline::ProcessOdometry(const v1::Envelope& env, PipelineOutput* out) {
  const v1::Odometry& msg = env.odometry();
  const int64_t t = msg.timestamp_ns();
  const Admission adm = ordering_.AdmitOdometry(t);
  if (adm == Admission::kLate || adm == Admission::kFarFuture) {
    counters_->rejected.Add(std::string("odometry/") + ToString(adm));
    return;
  }
  if (adm == Admission::kNewEpoch) StartNewEpoch(t, out);

  const est::OdometrySample sample = ToOdometrySample(msg);
  const uint64_t solves_before = estimator_->Stats().solves;
  est::InputResult result = est::InputResult::kAccepted;
  try {
    // The pose first (cheap), then the update that may run a solve.
    v1::PoseEstimate pose = ToProto(estimator_->CorrectedPose(sample), msg.pose());
    if (pose_sink_) {
      pose_sink_(std::move(pose));
    } else {
      out->poses.push_back(std::move(pose));
    }
    estimator_->AddOdometry(sample, &result);
  } catch (const std::exception& e) {
    LOG(ERROR) << "estimator threw on odometry at t=" << t << ": " << e.what();
    counters_->other.Add("pipeline/core_exception");
    return;
  }
  if (estimator_->Stats().solves != solves_before) out->solved = true;
  if (result != est::InputResult::kAccepted) {
    // The ordering policy keeps these out; a pose was published already.
    counters_->rejected.Add(std::string("odometry/") + est::ToString(result));
    return;
  }
  turn_check_.AddOdometry(sample);

  // The reference time moved: drop what is now beyond max_future of it (only
  // possible for items buffered before the first odometry), then release.
  const size_t evicted = buffer_.EraseAfter(ordering_.FutureLimit());
  if (evicted > 0) counters_->other.Add("pipeline/buffered_far_future", evicted);
  Release(out);
}

void Pipeline::ProcessBuffered(v1::Envelope env, const char* kind, PipelineOutput* out) {
  const int64_t t = SensorTimeNs(env);
  const Admission adm = ordering_.AdmitBuffered(t);
  if (adm != Admission::kAccepted) {
    counters_->rejected.Add(std::string(kind) + "/" + ToString(adm));
    return;
  }
  buffer_.Insert(t, std::move(env));
  // Capacity: release the oldest even though their time has not come, so
  // memory stays bounded when odometry stops; later items older than them
  // become late.
  released_.clear();
  const size_t forced = buffer_.PopOverflow(&released_);
  if (forced > 0) counters_->other.Add("pipeline/reorder_forced_release", forced);
  for (auto& [ti, e] : released_) {
    ordering_.OnReleased(ti);
    Feed(e, out);
  }
  Release(out);
}

void Pipeline::Release(PipelineOutput* out) {
  int64_t threshold = 0;
  if (!ordering_.ReleaseThreshold(&threshold)) return;
  released_.clear();
  buffer_.PopUntil(threshold, &released_);
  for (auto& [t, e] : released_) {
    ordering_.OnReleased(t);
    Feed(e, out);
  }
}

void Pipeline::Flush(PipelineOutput* out) {
  released_.clear();
  buffer_.PopAll(&released_);
  for (auto& [t, e] : released_) {
    ordering_.OnReleased(t);
    Feed(e, out);
  }
}

void Pipeline::StartNewEpoch(int64_t t_ns, PipelineOutput* out) {
  LOG(WARNING) << "sensor clock jumped: a consistent run of odometry at t=" << t_ns
               << " ns is far from the previous time; starting a new epoch (buffer flushed, "
                  "estimator reset keeping the AP map)";
  counters_->other.Add("pipeline/epoch_changes");
  // The old epoch's buffered items still go in, in their order, before the
  // reset (the ordering state is already that of the new epoch).
  released_.clear();
  buffer_.PopAll(&released_);
  for (auto& [t, e] : released_) Feed(e, out);
  estimator_->Reset(/*keep_map=*/true);
  if (frontend_) frontend_->Reset();
  turn_check_.Reset();  // yaw before the jump is not comparable
  turn_report_ = {};
}

void Pipeline::Feed(const v1::Envelope& env, PipelineOutput* out) {
  try {
    if (env.has_bearing()) {
      FeedBearing(env.bearing());
    } else if (env.has_csi()) {
      FeedCsi(env.csi(), out);
    }
  } catch (const std::exception& e) {
    LOG(ERROR) << "core threw on a " << (env.has_csi() ? "CSI packet" : "bearing") << ": "
               << e.what();
    counters_->other.Add("pipeline/core_exception");
  }
}

void Pipeline::FeedBearing(const v1::Bearing& msg) {
  const est::BearingMeasurement b = ToBearingMeasurement(msg);
  CheckTurn(b);
  CountEstimatorResult(estimator_->AddBearing(b), false);
}

void Pipeline::CheckTurn(const est::BearingMeasurement& b) {
  turn_check_.AddBearing(b);
  if (turn_check_.turns_seen() == turns_reported_) return;
  turns_reported_ = turn_check_.turns_seen();
  turn_report_ = turn_check_.Report();
  const est::TurnConsistencyReport& r = turn_report_;
  const est::TurnVerdict v = r.overall.verdict;
  if (turn_warning_logged_ || v == est::TurnVerdict::kNotEnoughTurns ||
      v == est::TurnVerdict::kConsistent) {
    return;
  }
  turn_warning_logged_ = true;
  std::string per_ap;
  for (const est::TurnConsistencyFigures& f : r.aps) {
    char figures[64];
    std::snprintf(figures, sizeof figures, "(ratio %.2f, %d turns)", f.median_ratio, f.turns);
    per_ap += " " + f.ap_id + "=" + est::ToString(f.verdict) + figures;
  }
  LOG(WARNING) << "array self-check: over " << r.overall.turns << " turns the bearings to fixed APs "
               << "changed by " << r.overall.median_ratio << " x -(the odometry's yaw change) "
               << "(1 expected): " << est::ToString(v) << ". Likely cause: "
               << est::LikelyCause(v) << ". Per AP:" << per_ap
               << ". Status.turn_consistency keeps the figures; logged once.";
}

bool Pipeline::EnsureFrontend(int channel) {
  if (frontend_) return true;
  if (frontend_failed_) return false;
  std::string why;
  auto geometry = BuildArrayGeometry(options_.array, channel, &why);
  if (!geometry) {
    LOG(ERROR) << "cannot build the array geometry from the first CSI packet: " << why
               << "; CSI is rejected until the configuration is fixed";
    frontend_failed_ = true;
    return false;
  }
  try {
    frontend_.emplace(options_.frontend, *geometry, options_.calibration);
  } catch (const std::exception& e) {
    LOG(ERROR) << "cannot build the CSI frontend: " << e.what();
    frontend_failed_ = true;
    return false;
  }
  LOG(INFO) << "CSI frontend: " << frontend_->array().Describe();
  return true;
}

void Pipeline::FeedCsi(const v1::CsiPacket& msg, PipelineOutput* out) {
  if (!EnsureFrontend(static_cast<int>(msg.channel()))) {
    counters_->rejected.Add("csi/no_array_geometry");
    return;
  }
  csi::CsiPacket packet;
  std::string why;
  if (!ToCsiPacket(msg, &packet, &why)) {
    counters_->rejected.Add("csi/untranslatable");
    return;
  }
  if (packet.num_rx != frontend_->array().num_antennas()) {
    counters_->rejected.Add("csi/antenna_count_mismatch");
    return;
  }
  const csi::FrontendCounters before = frontend_->counters();
  csi::AddResult r = frontend_->AddPacket(packet);
  // Room made in the frontend's full transmitter table (frontend.h).
  if (frontend_->counters().transmitters_dropped != before.transmitters_dropped) {
    counters_->other.Add("frontend/transmitters_dropped_idle");
  }
  if (frontend_->counters().transmitters_evicted != before.transmitters_evicted) {
    counters_->other.Add("frontend/transmitters_evicted");
  }
  if (r.result != csi::PacketResult::kAccepted) {
    counters_->rejected.Add(std::string("csi/") + csi::ToString(r.result));
    return;
  }
  if (r.bearing) AddFrontendBearing(*r.bearing, out);
}

void Pipeline::AddFrontendBearing(const csi::Bearing& b, PipelineOutput* out) {
  ++bearings_emitted_;
  if (options_.emit_bearings) out->bearings.push_back(ToProto(b));
  const est::BearingMeasurement m = ToBearingMeasurement(b);
  CheckTurn(m);
  CountEstimatorResult(estimator_->AddBearing(m), true);
}

void Pipeline::CountEstimatorResult(est::InputResult r, bool from_csi) {
  if (r == est::InputResult::kAccepted) {
    counters_->other.Add(from_csi ? "estimator/csi_bearing_accepted"
                                  : "estimator/bearing_accepted");
    return;
  }
  if (r == est::InputResult::kBuffered) {
    counters_->other.Add(from_csi ? "estimator/csi_bearing_buffered"
                                  : "estimator/bearing_buffered");
    return;
  }
  // A producer's bearing is a message: its refusal is a rejection. A
  // frontend bearing is derived data: counted with the estimator's figures.
  if (from_csi) {
    counters_->other.Add(std::string("estimator/csi_bearing_") + est::ToString(r));
  } else {
    counters_->rejected.Add(std::string("bearing/") + est::ToString(r));
  }
}

void Pipeline::Reset(bool keep_map) {
  const size_t discarded = buffer_.size();
  if (discarded > 0) counters_->other.Add("pipeline/reset_discarded", discarded);
  buffer_.Clear();
  ordering_.Reset();
  estimator_->Reset(keep_map);
  if (frontend_) frontend_->Reset();
  turn_check_.Reset();
  turn_report_ = {};
}

std::vector<est::ApEstimate> Pipeline::ApMap() const { return estimator_->ApMap(); }

void Pipeline::LoadApMap(const std::vector<est::ApEstimate>& aps) { estimator_->LoadApMap(aps); }

est::EstimatorStats Pipeline::Stats() const { return estimator_->Stats(); }

}  // namespace viwid::daemon
