// viwid record --output R [--tum EST.tum] [--map-output APS.csv] [--endpoint URL | --config FILE]
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

#include "viwid/client/subscriber.h"
#include "viwid/io/recording.h"
#include "viwid/io/version.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/daemon_options.h"
#include "viwid/tool/stop_signal.h"
#include "viwid/tool/text.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {

int CmdRecord(int argc, char** argv) {
  ArgParser p("record", "--output R [--tum EST.tum] [--map-output APS.csv] [--endpoint URL]",
              "Subscribes to a daemon and writes what it publishes — corrected poses,\n"
              "map->odom corrections, AP maps (and with --bearings the frontend's bearings)\n"
              "— to recording R, and the poses to a TUM file. Stops on SIGINT/SIGTERM, after\n"
              "--duration seconds, or --idle-timeout seconds after the last pose.\n"
              "With --ready-file, the file is created once the subscription is known to be\n"
              "live (the first message arrived; the daemon publishes its status every\n"
              "second), so a script can start a replay without losing the first poses.");
  p.AddOption("output", "R", "the recording to write (required)");
  p.AddOption("tum", "EST.tum", "also write the poses as TUM");
  p.AddOption("map-output", "APS.csv", "write the last AP map (CSV, or JSON for *.json)");
  p.AddFlag("bearings", "also record the frontend's bearings");
  p.AddOption("duration", "S", "stop after S seconds");
  p.AddOption("idle-timeout", "S", "stop S seconds after the last pose (once one arrived)");
  p.AddOption("ready-file", "FILE", "create FILE once the subscription is live");
  AddDaemonOptions(p, "the daemon's publish endpoint (default: the daemon's default)");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  if (!p.Has("output")) throw UsageError("--output is required");
  // <= 0: no limit.
  const double duration = p.Has("duration") ? p.GetDouble("duration") : 0.0;
  const double idle = p.Has("idle-timeout") ? p.GetDouble("idle-timeout") : 0.0;

  std::vector<std::string> topics = {client::kTopicPose, client::kTopicMapToOdom,
                                     client::kTopicApMap, client::kTopicStatus};
  if (p.GetFlag("bearings")) topics.push_back(client::kTopicBearing);
  client::SubscriberOptions so;
  so.socket = DaemonSocketOptions(p);
  client::Subscriber sub(EndpointOr(p, DaemonEndpoints(p).publish), topics, so);

  v1::RecordingHeader header;
  header.set_producer(std::string("viwid record ") + io::Version());
  header.set_description("what viwidd published");
  io::RecordingWriter writer;
  std::string error;
  if (!writer.Open(p.Get("output"), header, &error)) throw std::runtime_error(error);
  InstallStopSignals();

  Trajectory poses;
  std::optional<v1::ApMap> last_map;
  bool ready = false;
  const auto start = std::chrono::steady_clock::now();
  auto last_pose = start;
  uint64_t n_pose = 0, n_other = 0;
  while (!StopRequested()) {
    const auto now = std::chrono::steady_clock::now();
    if (duration > 0 && std::chrono::duration<double>(now - start).count() >= duration) break;
    if (idle > 0 && n_pose > 0 && std::chrono::duration<double>(now - last_pose).count() >= idle) {
      break;
    }
    std::optional<client::Published> m = sub.Receive(100);
    if (!m) continue;
    if (!ready) {
      ready = true;
      if (p.Has("ready-file")) WriteFileText(p.Get("ready-file"), "ready\n");
    }
    v1::Envelope e;
    if (auto* pose = std::get_if<v1::PoseEstimate>(&m->value)) {
      poses.push_back({pose->timestamp_ns(), FromProto(pose->pose())});
      last_pose = std::chrono::steady_clock::now();
      ++n_pose;
      *e.mutable_pose() = std::move(*pose);
    } else if (auto* mo = std::get_if<v1::MapToOdom>(&m->value)) {
      *e.mutable_map_to_odom() = std::move(*mo);
    } else if (auto* map = std::get_if<v1::ApMap>(&m->value)) {
      last_map = *map;
      *e.mutable_ap_map() = std::move(*map);
    } else if (auto* b = std::get_if<v1::Bearing>(&m->value)) {
      *e.mutable_bearing() = std::move(*b);
    } else {
      continue;  // status: only used to know the subscription is live
    }
    if (!e.has_pose()) ++n_other;
    if (!writer.Append(e, &error)) throw std::runtime_error(error);
  }
  if (!writer.Close(&error)) throw std::runtime_error(error);
  if (p.Has("tum")) WriteTum(p.Get("tum"), poses);
  if (p.Has("map-output")) {
    if (last_map)
      WriteApMap(p.Get("map-output"), *last_map);
    else
      std::cerr << "viwid record: warning: no AP map was published; " << p.Get("map-output")
                << " not written\n";
  }
  std::printf("recorded %llu poses and %llu other messages to %s\n",
              static_cast<unsigned long long>(n_pose), static_cast<unsigned long long>(n_other),
              p.Get("output").c_str());
  if (sub.malformed()) {
    std::printf("(%llu malformed messages skipped)\n",
                static_cast<unsigned long long>(sub.malformed()));
  }
  return 0;
}

}  // namespace viwid::tool
