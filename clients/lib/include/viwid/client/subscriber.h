// Receives what a daemon publishes: a SUB socket connected to its PUB, each
// message two frames [topic, payload], the payload a serialized message of the
// topic's type:
//   "pose"        viwid.v1.PoseEstimate  (per odometry message)
//   "map_to_odom" viwid.v1.MapToOdom     (per odometry message)
//   "ap_map"      viwid.v1.ApMap         (periodically)
//   "status"      viwid.v1.Status        (periodically)
//   "bearing"     viwid.v1.Bearing       (the CSI frontend's output, for debugging)
//
// PUB/SUB never slows the daemon: a subscriber that is slow loses messages
// beyond its high-water mark, and one that connects late misses what was sent
// before its subscription reached the daemon (ZeroMQ's "slow joiner"). Wait
// for the first message before relying on the stream.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "viwid/client/endpoints.h"
#include "viwid/v1/estimates.pb.h"
#include "viwid/v1/sensors.pb.h"
#include "viwid/v1/status.pb.h"

namespace viwid::client {

inline constexpr const char* kTopicPose = "pose";
inline constexpr const char* kTopicMapToOdom = "map_to_odom";
inline constexpr const char* kTopicApMap = "ap_map";
inline constexpr const char* kTopicStatus = "status";
inline constexpr const char* kTopicBearing = "bearing";
// Every topic the daemon publishes.
std::vector<std::string> AllTopics();

// One published message, parsed by topic. `value` holds std::monostate for an
// unknown topic (payload kept raw), never for a known one.
struct Published {
  std::string topic;
  std::string payload;  // the serialized message as received
  std::variant<std::monostate, v1::PoseEstimate, v1::MapToOdom, v1::ApMap, v1::Status, v1::Bearing>
      value;
};

struct SubscriberOptions {
  SocketOptions socket;
  int receive_hwm = 100000;  // messages buffered here before ZeroMQ drops
};

class Subscriber {
 public:
  // Connects to `endpoint` and subscribes to `topics` (exact topic names).
  Subscriber(const std::string& endpoint, const std::vector<std::string>& topics = AllTopics(),
             const SubscriberOptions& options = {});
  ~Subscriber();
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  // The next message of a subscribed topic, or nullopt when none arrived
  // within timeout_ms (< 0: wait forever; the limit holds however many
  // messages are skipped meanwhile). Malformed messages (wrong frame count,
  // payload that does not parse as the topic's type) are skipped and
  // counted; topics that only share a subscribed prefix are skipped.
  std::optional<Published> Receive(int timeout_ms);

  uint64_t received() const;   // messages returned so far
  uint64_t malformed() const;  // messages skipped as malformed

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace viwid::client
