// Lossless "as fast as the daemon takes it" for replay --fast.
//
// The daemon drops input when its ingest queue is full (by design: a live
// producer must never stall it), so a replay that just pushes would lose
// data. Instead the replay keeps the number of its messages in flight — sent
// but not yet taken off the ingest queue by the estimator thread — below a
// window, reading the daemon's counters over the control socket:
//
//   taken     = Δ received (validated and queued)
//             + Δ rejected for validation reasons (counted instead of received)
//             + Δ dropped at the ingest queue (none within the window)
//   in_flight = sent − taken + queue_depth["ingest"]
//
// Δ is against the status read at the start, so other producers' earlier
// messages don't count; their current ones only make the estimate
// conservative. The window stays well below limits.queue_capacity (4096 by
// default) and the ingest queue's byte bound.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "viwid/client/control.h"
#include "viwid/v1/status.pb.h"

namespace viwid::tool {

struct FlowCounters {
  uint64_t taken = 0;  // as above, absolute
  uint64_t ingest_depth = 0;
  uint64_t dropped = 0;  // sum of every dropped counter, absolute
  uint64_t received = 0;
  uint64_t rejected = 0;  // every rejected counter, absolute
};
// Reads the counters the flow control needs out of a status.
FlowCounters ReadFlowCounters(const v1::Status& status);

class FlowControl {
 public:
  // window: most messages in flight. stall_timeout: give up when the daemon
  // takes nothing for this long while messages are in flight.
  FlowControl(client::ControlClient* control, uint64_t window,
              std::chrono::milliseconds stall_timeout);

  // Reads the starting counters; throws std::runtime_error if the daemon
  // does not answer.
  void Start();
  // Blocks until one more message may be sent (`sent` sent so far). Throws on
  // a stall or a daemon that stopped answering.
  void WaitForCredit(uint64_t sent);
  // Blocks until every sent message has been taken and the ingest queue is
  // empty.
  void Drain(uint64_t sent);

  // Differences since Start(), as of the last status read.
  uint64_t received() const { return last_.received - start_.received; }
  uint64_t rejected() const { return last_.rejected - start_.rejected; }
  uint64_t dropped() const { return last_.dropped - start_.dropped; }
  uint64_t status_requests() const { return requests_; }

 private:
  int64_t InFlight(uint64_t sent) const;
  void Poll();

  client::ControlClient* control_;
  uint64_t window_;
  std::chrono::milliseconds stall_timeout_;
  FlowCounters start_, last_;
  uint64_t credit_ = 0;  // messages that may be sent before asking again
  uint64_t requests_ = 0;
  std::chrono::steady_clock::time_point last_progress_;
};

}  // namespace viwid::tool
