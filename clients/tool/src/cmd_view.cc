// viwid view [R.viwidrec [--groundtruth GT.tum]] [--listen HOST:PORT] [--endpoint URL | --config
// FILE]
//
// Glue: a daemon's publish socket (or a recording) -> ViewState -> the HTTP
// server's event stream. The page (clients/tool/view/) draws it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include "viwid/client/subscriber.h"
#include "viwid/io/recording.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/daemon_options.h"
#include "viwid/tool/stop_signal.h"
#include "viwid/tool/text.h"
#include "viwid/tool/tum.h"
#include "viwid/tool/view_http.h"
#include "viwid/tool/view_page.h"
#include "viwid/tool/view_state.h"

namespace viwid::tool {
namespace {

std::string Event(const char* name, const std::string& json) {
  return std::string("event: ") + name + "\ndata: " + json + "\n\n";
}

// Reads a recording of what a daemon published (viwid record [--bearings]).
// Throws when it holds no poses.
void LoadRecording(const std::string& path, ViewState* state) {
  io::RecordingReader reader;
  if (!reader.Open(path)) throw std::runtime_error(reader.error().message);
  v1::Envelope e;
  uint64_t sensor_inputs = 0;
  while (reader.Next(&e)) {
    if (e.has_pose()) {
      state->OnPose(e.pose());
    } else if (e.has_ap_map()) {
      state->OnApMap(e.ap_map());
    } else if (e.has_bearing()) {
      state->OnBearing(e.bearing());
    } else if (e.has_map_to_odom()) {
      state->OnMapToOdom(e.map_to_odom());
    } else if (e.has_odometry() || e.has_csi()) {
      ++sensor_inputs;
    }
  }
  if (!reader.error().ok()) {
    std::cerr << "viwid view: warning: " << reader.error().message
              << "; showing what came before\n";
  }
  if (state->poses_received() == 0) {
    throw std::runtime_error(
        path + " holds no poses" +
        (sensor_inputs ? " (it is a recording of sensor input: replay it to a daemon and record "
                         "the output with `viwid record --bearings --output R`, then view R)"
                       : ""));
  }
}

}  // namespace

int CmdView(int argc, char** argv) {
  ArgParser p("view", "[R.viwidrec [--groundtruth GT.tum]] [--listen HOST:PORT] [--endpoint URL]",
              "A live view in the browser: serves a page at http://HOST:PORT/ (loopback by\n"
              "default) that draws the map frame with the corrected and the odometry's\n"
              "trajectory, the robot's pose and heading, each AP with its 2-sigma ellipse,\n"
              "state and counters, the latest bearing rays, and the daemon's status and\n"
              "rejects. Without R it subscribes to a daemon's published topics (read-only:\n"
              "it sends the daemon nothing) and pushes them to the page as server-sent\n"
              "events; with R (a recording from `viwid record --bearings`) it shows that run\n"
              "with a time slider, and with --groundtruth the ground truth and the XY error.\n"
              "Stops on SIGINT/SIGTERM or after --duration seconds.");
  p.AddPositional("R", "a recording of a daemon's output (viwid record)", false);
  p.AddOption("groundtruth", "GT.tum", "ground truth to draw and to compute the XY error against");
  p.AddOption("listen", "HOST:PORT", "where the page is served; port 0 picks a free one",
              "127.0.0.1:8080");
  p.AddOption("page-dir", "DIR", "the page's files (default: the installed ones)");
  p.AddOption("update-hz", "HZ", "updates pushed to the page per second (1..50)", "10");
  p.AddOption("max-streams", "N", "pages open at once (1..64)", "8");
  p.AddOption("duration", "S", "stop after S seconds");
  p.AddOption("url-file", "FILE", "write the page's URL to FILE once it is served");
  AddDaemonOptions(p, "the daemon's publish endpoint (default: the daemon's default)");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  const bool replay = p.Has("R");
  if (p.Has("groundtruth") && !replay) {
    throw UsageError("--groundtruth needs a recording R (a live daemon has no ground truth)");
  }
  const int update_hz = p.GetInt("update-hz", 1, 50);
  const double duration = p.Has("duration") ? p.GetDouble("duration") : 0.0;

  // The array's mounting, to draw bearings from the array at their angle.
  const v1::DaemonConfig config = DaemonConfigOption(p);
  ViewMount mount;
  mount.x = config.array().mount_x_m();
  mount.y = config.array().mount_y_m();
  mount.yaw = config.array().mount_yaw_rad();

  std::mutex mutex;  // guards state: the server thread reads snapshots
  ViewState state(replay ? ViewState::Mode::kRecording : ViewState::Mode::kLive, mount);
  if (replay) {
    if (p.Has("groundtruth")) state.SetGroundTruth(ReadTum(p.Get("groundtruth")));
    state.SetSource(p.Get("R"));
    LoadRecording(p.Get("R"), &state);
  }

  HttpLimits limits;
  limits.max_streams = p.GetInt("max-streams", 1, 64);
  HttpServer server(limits);
  const std::string page_dir = FindViewPageDir(p.Has("page-dir") ? p.Get("page-dir") : "");
  for (ViewPageFile& f : LoadViewPage(page_dir)) {
    server.AddFile(f.path, f.content_type, std::move(f.body));
  }
  server.SetStream("/events", [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return Event("snapshot", state.SnapshotJson());
  });
  std::string error;
  if (!server.Listen(p.Get("listen"), &error)) throw std::runtime_error(error);

  // Subscribe before serving, so a page never waits on a socket that is not there.
  std::unique_ptr<client::Subscriber> sub;
  if (!replay) {
    const std::string endpoint = EndpointOr(p, DaemonEndpoints(p).publish);
    client::SubscriberOptions so;
    so.socket = DaemonSocketOptions(p);
    sub = std::make_unique<client::Subscriber>(
        endpoint,
        std::vector<std::string>{client::kTopicPose, client::kTopicMapToOdom, client::kTopicApMap,
                                 client::kTopicStatus, client::kTopicBearing},
        so);
    std::lock_guard<std::mutex> lock(mutex);
    state.SetSource(endpoint);
  }
  InstallStopSignals();
  server.Start();
  std::string host = p.Get("listen").substr(0, p.Get("listen").rfind(':'));
  if (host.empty() || host == "0.0.0.0" || host == "[::]") host = "127.0.0.1";
  const std::string url = "http://" + host + ":" + std::to_string(server.port()) + "/";
  std::printf("viwid view: open %s (page: %s)\n", url.c_str(), page_dir.c_str());
  std::fflush(stdout);
  if (p.Has("url-file")) WriteFileText(p.Get("url-file"), url + "\n");

  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::milliseconds(1000 / update_hz);
  auto next_update = start + period;
  while (!StopRequested()) {
    const auto now = std::chrono::steady_clock::now();
    if (duration > 0 && std::chrono::duration<double>(now - start).count() >= duration) break;
    if (sub) {
      // Drain what has arrived until the next update is due.
      const int wait_ms = static_cast<int>(std::max<int64_t>(
          0, std::chrono::duration_cast<std::chrono::milliseconds>(next_update - now).count()));
      std::optional<client::Published> m = sub->Receive(wait_ms);
      if (m) {
        std::lock_guard<std::mutex> lock(mutex);
        if (auto* pose = std::get_if<v1::PoseEstimate>(&m->value)) {
          state.OnPose(*pose);
        } else if (auto* mo = std::get_if<v1::MapToOdom>(&m->value)) {
          state.OnMapToOdom(*mo);
        } else if (auto* map = std::get_if<v1::ApMap>(&m->value)) {
          state.OnApMap(*map);
        } else if (auto* s = std::get_if<v1::Status>(&m->value)) {
          state.OnStatus(*s);
        } else if (auto* b = std::get_if<v1::Bearing>(&m->value)) {
          state.OnBearing(*b);
        }
      }
    } else {
      std::this_thread::sleep_until(next_update);
    }
    if (std::chrono::steady_clock::now() >= next_update) {
      next_update += period;
      if (std::chrono::steady_clock::now() > next_update) {
        next_update = std::chrono::steady_clock::now() + period;  // fell behind: no burst
      }
      if (sub) {
        std::string json;
        {
          std::lock_guard<std::mutex> lock(mutex);
          json = state.UpdateJson();
        }
        if (!json.empty()) server.Broadcast(Event("update", json));
      }
    }
  }
  server.Stop();
  const HttpStats st = server.stats();
  std::printf(
      "viwid view: %llu poses; served %llu files, %llu streams (%llu dropped as too slow); "
      "refused %llu busy, %llu bad, %llu unknown paths, %llu foreign hosts, %llu too large, "
      "%llu timed out\n",
      static_cast<unsigned long long>(state.poses_received()),
      static_cast<unsigned long long>(st.responses),
      static_cast<unsigned long long>(st.streams_opened),
      static_cast<unsigned long long>(st.streams_dropped),
      static_cast<unsigned long long>(st.refused_busy),
      static_cast<unsigned long long>(st.bad_request),
      static_cast<unsigned long long>(st.not_found),
      static_cast<unsigned long long>(st.forbidden_host),
      static_cast<unsigned long long>(st.too_large), static_cast<unsigned long long>(st.timed_out));
  if (sub && sub->malformed()) {
    std::printf("(%llu malformed messages skipped)\n",
                static_cast<unsigned long long>(sub->malformed()));
  }
  return 0;
}

}  // namespace viwid::tool
