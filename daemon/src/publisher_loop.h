// Internal: the publisher thread. Owns the PUB socket; sends each egress item
// as a two-frame message [topic, serialized message] and the status on its
// interval. PUB never blocks: beyond a subscriber's high-water mark ZeroMQ
// drops for that subscriber only.
#pragma once

#include <zmq.hpp>

#include "runtime.h"

namespace viwid::daemon {

// Topic names (the first frame; subscribers filter on them by prefix).
inline constexpr char kTopicPose[] = "pose";
inline constexpr char kTopicMapToOdom[] = "map_to_odom";
inline constexpr char kTopicApMap[] = "ap_map";
inline constexpr char kTopicStatus[] = "status";
inline constexpr char kTopicBearing[] = "bearing";

void RunPublisher(Runtime* rt, zmq::socket_t socket);

}  // namespace viwid::daemon
