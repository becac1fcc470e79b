#include "fault_helpers.h"

#include <dirent.h>

#include <cmath>

#include "viwid/daemon/translate.h"
#include "viwid/io/map_file.h"

namespace viwid::daemon::testing {

const Feed& OfficeFeed() {
  static const Feed feed = [] {
    FeedOptions fo;
    fo.duration_s = 60;
    fo.seed = 5;
    fo.bearing_error_scale = 0.3;
    return MakeFeed(fo);
  }();
  return feed;
}

std::string FaultConfigText(const Feed& feed) {
  return MatchingConfigText(feed.run) +
         "persistence { checkpoint_interval_s: 0.2 }\n"
         "publish { map_interval_s: 0.2 status_interval_s: 0.2 }\n"
         "estimator { max_solve_time_s: 10 }\n";
}

std::vector<v1::Envelope> Slice(const std::vector<v1::Envelope>& envelopes, size_t begin,
                                size_t end) {
  end = std::min(end, envelopes.size());
  begin = std::min(begin, end);
  return std::vector<v1::Envelope>(envelopes.begin() + static_cast<std::ptrdiff_t>(begin),
                                   envelopes.begin() + static_cast<std::ptrdiff_t>(end));
}

Session::Session(DaemonProcess* d)
    : sub_(d->context(), d->publish_endpoint(), {"pose", "status"}),
      producer_(d->context(), d->input_endpoint()) {
  live_ = WaitForTopic(&sub_, "status", std::chrono::seconds(5));
}

bool Session::Replay(const std::vector<v1::Envelope>& envelopes) {
  return testing::Replay(&producer_, &sub_, envelopes, 50, &poses_);
}

std::vector<std::string> FilesIn(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name != "." && name != "..") out.push_back(name);
    }
    closedir(d);
  }
  return out;
}

std::optional<v1::MapFile> ReadCheckpoint(const DaemonProcess& d, std::string* error) {
  v1::MapFile file;
  if (!io::ReadMapFile(d.checkpoint_path(), &file, error)) return std::nullopt;
  return file;
}

double MaxXyDifference(const v1::ApMap& a, const v1::ApMap& b, int* common) {
  double worst = 0.0;
  *common = 0;
  for (const auto& x : a.aps()) {
    for (const auto& y : b.aps()) {
      if (x.ap_mac() != y.ap_mac()) continue;
      ++*common;
      worst = std::max(worst, std::hypot(x.position().x() - y.position().x(),
                                         x.position().y() - y.position().y()));
    }
  }
  return worst;
}

std::map<int64_t, Eigen::Isometry3d> PosesByTime(const std::vector<v1::PoseEstimate>& poses) {
  std::map<int64_t, Eigen::Isometry3d> out;
  for (const auto& p : poses) out[p.timestamp_ns()] = ToIsometry(p.pose());
  return out;
}

}  // namespace viwid::daemon::testing
