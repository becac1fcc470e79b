#include "status_builder.h"

#include <sstream>

#include "viwid/daemon/translate.h"
#include "viwid/io/version.h"

namespace viwid::daemon {

namespace {
void CopyInto(const Counters& c, google::protobuf::Map<std::string, uint64_t>* out) {
  for (const auto& [k, v] : c.Snapshot()) (*out)[k] = v;
}
}  // namespace

v1::Status BuildStatus(const Runtime& rt) {
  v1::Status s;
  s.set_version(io::Version());
  s.set_uptime_s(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - rt.start_time).count());
  CopyInto(rt.counters.received, s.mutable_received());
  CopyInto(rt.counters.rejected, s.mutable_rejected());
  CopyInto(rt.counters.dropped, s.mutable_dropped());
  CopyInto(rt.counters.other, s.mutable_counters());

  const EstimatorSnapshot e = rt.shared.Estimator();
  auto& depth = *s.mutable_queue_depth();
  depth["ingest"] = rt.ingest_queue.size();
  depth["egress"] = rt.egress_queue.size();
  depth["commands"] = rt.commands.size();
  depth["reorder"] = e.reorder_depth;

  *s.mutable_solve() = e.timing;
  s.set_window_keyframes(e.stats.window_keyframes);
  s.set_window_span_s(e.stats.window_span_s);
  s.set_num_aps(e.stats.num_aps);
  s.set_num_aps_active(e.stats.num_aps_active);
  s.set_prior_dimension(e.stats.prior_dimension);
  if (e.has_sensor_time) s.set_last_sensor_time_ns(e.last_sensor_time_ns);
  s.set_bearings_emitted(e.bearings_emitted);
  ToProto(e.turn_consistency, s.mutable_turn_consistency());
  auto& other = *s.mutable_counters();
  other["estimator/keyframes_marginalized"] = e.stats.keyframes_marginalized;
  other["estimator/bearings_accepted_total"] = e.stats.bearings_accepted;
  other["estimator/bearings_gated_total"] = e.stats.bearings_gated;
  other["estimator/parameter_blocks"] = e.stats.num_parameter_blocks;
  other["estimator/residual_blocks"] = e.stats.num_residual_blocks;
  other["estimator/pose_covariance_unavailable_total"] = e.stats.pose_covariance_unavailable;
  other["estimator/aps_evicted_total"] = e.stats.aps_evicted;

  const PersistenceHealth p = rt.shared.Persistence();
  s.set_state_dir(p.state_dir);
  s.set_last_checkpoint_unix_ns(p.last_checkpoint_unix_ns);
  s.set_checkpoint_error(p.checkpoint_error);
  s.set_peak_rss_bytes(PeakRssBytes());
  const HeapUsage heap = CurrentHeapUsage();
  other["process/heap_in_use_bytes"] = heap.in_use;
  other["process/heap_held_bytes"] = heap.held;
  return s;
}

std::string StatusLine(const v1::Status& s) {
  uint64_t received = 0, rejected = 0, dropped = 0;
  for (const auto& [k, v] : s.received()) received += v;
  for (const auto& [k, v] : s.rejected()) rejected += v;
  for (const auto& [k, v] : s.dropped()) dropped += v;
  std::ostringstream os;
  os << "received " << received << ", rejected " << rejected << ", dropped " << dropped
     << ", APs " << s.num_aps() << " (" << s.num_aps_active() << " active), window "
     << s.window_keyframes() << " keyframes";
  if (!s.checkpoint_error().empty()) os << ", checkpoint error: " << s.checkpoint_error();
  const std::string& turns = s.turn_consistency().overall().verdict();
  if (!turns.empty() && turns != "consistent" && turns != "not_enough_turns") {
    os << ", array self-check: " << turns;
  }
  return os.str();
}

}  // namespace viwid::daemon
