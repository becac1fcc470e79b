#include "publisher_loop.h"

#include <glog/logging.h>

#include <string>
#include <utility>
#include <vector>

#include "status_builder.h"

namespace viwid::daemon {

namespace {

constexpr auto kPopTimeout = std::chrono::milliseconds(50);

class Publisher {
 public:
  Publisher(Runtime* rt, zmq::socket_t socket)
      : rt_(rt),
        socket_(std::move(socket)),
        status_period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(
                std::max(0.05, rt->config.publish().status_interval_s())))) {}

  void Run() {
    NameThisThread("viwid-publisher");
    auto next_status = std::chrono::steady_clock::now();
    while (true) {
      rt_->shared.Beat(Worker::kPublisher);
      if (auto item = rt_->egress_queue.Pop(kPopTimeout)) {
        Send(std::move(*item));
      } else if (rt_->stop_publisher.load()) {
        break;  // stop only once the queue is empty (the daemon bounds the wait)
      }
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_status) {
        SendMessage(kTopicStatus, BuildStatus(*rt_));
        next_status = now + status_period_;
      }
    }
    SendMessage(kTopicStatus, BuildStatus(*rt_));
  }

 private:
  void Send(EgressItem item) {
    switch (item.kind) {
      case EgressItem::Kind::kPose: {
        if (item.received_steady_ns > 0) {
          item.pose.set_latency_ns(SteadyNowNs() - item.received_steady_ns);
        }
        SendMessage(kTopicPose, item.pose);
        v1::MapToOdom m;
        m.set_timestamp_ns(item.pose.timestamp_ns());
        *m.mutable_transform() = item.pose.map_to_odom();
        SendMessage(kTopicMapToOdom, m);
        break;
      }
      case EgressItem::Kind::kBearing:
        SendMessage(kTopicBearing, item.bearing);
        break;
      case EgressItem::Kind::kMap:
        if (item.map) SendMessage(kTopicApMap, *item.map);
        break;
    }
  }

  void SendMessage(const char* topic, const google::protobuf::MessageLite& msg) {
    if (!msg.SerializeToString(&buffer_)) {
      rt_->counters.other.Add("publish/serialize_error");
      return;
    }
    try {
      // PUB with dontwait: never blocks; a subscriber at its HWM just misses it.
      if (!socket_.send(zmq::buffer(topic, std::char_traits<char>::length(topic)),
                        zmq::send_flags::sndmore | zmq::send_flags::dontwait) ||
          !socket_.send(zmq::buffer(buffer_), zmq::send_flags::dontwait)) {
        rt_->counters.dropped.Add("publish");
        return;
      }
      rt_->counters.other.Add(PublishedKey(topic));
    } catch (const zmq::error_t& e) {
      rt_->counters.dropped.Add("publish");
      LOG_EVERY_N(ERROR, 1000) << "publish failed: " << e.what();
    }
  }

  // "published/<topic>", built once per topic instead of once per message
  // (a heap allocation for the longer names).
  const std::string& PublishedKey(const char* topic) {
    for (const auto& [t, key] : published_keys_) {
      if (t == topic) return key;
    }
    published_keys_.emplace_back(topic, std::string("published/") + topic);
    return published_keys_.back().second;
  }

  Runtime* rt_;
  zmq::socket_t socket_;
  const std::chrono::steady_clock::duration status_period_;
  std::string buffer_;
  std::vector<std::pair<const char*, std::string>> published_keys_;  // by topic pointer
};

}  // namespace

void RunPublisher(Runtime* rt, zmq::socket_t socket) {
  Publisher p(rt, std::move(socket));
  p.Run();
}

}  // namespace viwid::daemon
