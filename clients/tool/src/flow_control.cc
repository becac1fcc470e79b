#include "viwid/tool/flow_control.h"

#include <set>
#include <stdexcept>
#include <thread>

#include "viwid/io/validate.h"

namespace viwid::tool {
namespace {

// Reasons the daemon's ingress uses (the validators' names); pipeline-level
// rejections (late, out of order, ...) come after "received" and must not
// be counted twice.
bool IsIngressReject(const std::string& key) {
  static const std::set<std::string> kReasons = [] {
    std::set<std::string> s;
    for (io::Reason r : io::kAllReasons) s.insert(io::ToString(r));
    s.insert("multipart");
    return s;
  }();
  const size_t slash = key.find('/');
  if (slash == std::string::npos) return false;
  return key.compare(0, slash, "envelope") == 0 || kReasons.count(key.substr(slash + 1)) > 0;
}

}  // namespace

FlowCounters ReadFlowCounters(const v1::Status& s) {
  FlowCounters c;
  for (const auto& [k, v] : s.received()) c.received += v;
  for (const auto& [k, v] : s.rejected()) {
    c.rejected += v;
    if (IsIngressReject(k)) c.taken += v;
  }
  for (const auto& [k, v] : s.dropped()) {
    c.dropped += v;
    // Dropped at the ingest queue ("ingest_queue/<kind>"): taken off the
    // socket too, just not kept. (None should be, within the window.)
    if (k.rfind("ingest_queue", 0) == 0) c.taken += v;
  }
  c.taken += c.received;
  auto it = s.queue_depth().find("ingest");
  c.ingest_depth = it == s.queue_depth().end() ? 0 : it->second;
  return c;
}

FlowControl::FlowControl(client::ControlClient* control, uint64_t window,
                         std::chrono::milliseconds stall_timeout)
    : control_(control), window_(window), stall_timeout_(stall_timeout) {}

void FlowControl::Poll() {
  const auto s = control_->Status();
  ++requests_;
  if (!s) throw std::runtime_error("flow control: " + s.error());
  const FlowCounters c = ReadFlowCounters(*s);
  if (c.taken != last_.taken || c.ingest_depth != last_.ingest_depth) {
    last_progress_ = std::chrono::steady_clock::now();
  }
  last_ = c;
}

void FlowControl::Start() {
  Poll();
  start_ = last_;
  credit_ = window_;
  last_progress_ = std::chrono::steady_clock::now();
}

int64_t FlowControl::InFlight(uint64_t sent) const {
  const int64_t taken = static_cast<int64_t>(last_.taken - start_.taken);
  return static_cast<int64_t>(sent) - taken + static_cast<int64_t>(last_.ingest_depth);
}

void FlowControl::WaitForCredit(uint64_t sent) {
  if (credit_ > 0) {
    --credit_;
    return;
  }
  // Hysteresis: once the window is full, wait until the daemon has taken
  // half of it, then send the free part without asking again. The daemon's
  // queue never runs dry (half a window is still queued) and the control
  // socket sees one request per millisecond of waiting, not one per message.
  const int64_t refill_below = static_cast<int64_t>(window_ / 2);
  for (;;) {
    Poll();
    const int64_t in_flight = InFlight(sent);
    if (in_flight <= refill_below || in_flight < 0) {
      const uint64_t free = window_ - static_cast<uint64_t>(std::max<int64_t>(in_flight, 0));
      credit_ = free - 1;  // this call takes one
      return;
    }
    if (std::chrono::steady_clock::now() - last_progress_ > stall_timeout_) {
      throw std::runtime_error("the daemon took no message for " +
                               std::to_string(stall_timeout_.count()) + " ms (" +
                               std::to_string(in_flight) + " in flight)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void FlowControl::Drain(uint64_t sent) {
  for (;;) {
    Poll();
    if (InFlight(sent) <= 0 && last_.ingest_depth == 0) return;
    if (std::chrono::steady_clock::now() - last_progress_ > stall_timeout_) {
      throw std::runtime_error("the daemon took no message for " +
                               std::to_string(stall_timeout_.count()) + " ms while draining (" +
                               std::to_string(InFlight(sent)) + " in flight)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace viwid::tool
