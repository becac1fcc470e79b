// Shared pieces of the fault-injection tests (daemon_fault_*_test.cc): a
// simulated run that maps its APs quickly, a producer + live subscriber on a
// started daemon, and comparisons of AP maps and checkpoint files.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "daemon_harness.h"
#include "sim_feed.h"
#include "viwid/v1/control.pb.h"

namespace viwid::daemon::testing {

// A 60 s office run (seed 5) with bearing errors at 0.3 of the realistic
// model. Its four APs are seen (buffering) from the first seconds; the first
// one gets a position (is triangulated) after 21 s of data, and stays the
// only positioned one in the 60 s.
const Feed& OfficeFeed();

// The daemon configuration of the fault tests for `feed`: the matching array,
// checkpoints, map snapshots and status every 0.2 s (a Session is live
// sooner, the checkpoint is at most ~0.4 s behind the estimator), and solves
// that end by their iteration bound rather than the wall-clock budget, so
// what the estimator knows at each point of the data does not depend on the
// machine's load.
std::string FaultConfigText(const Feed& feed);

// envelopes[begin, end)
std::vector<v1::Envelope> Slice(const std::vector<v1::Envelope>& envelopes, size_t begin,
                                size_t end);

// A producer and a subscriber (pose, status) on a started daemon.
class Session {
 public:
  explicit Session(DaemonProcess* d);
  // The subscription is live (a status message arrived).
  bool live() const { return live_; }
  // Sends in order, at most 50 odometry messages ahead of their poses; true
  // when every odometry message got its pose (appended to poses()).
  bool Replay(const std::vector<v1::Envelope>& envelopes);
  Producer& producer() { return producer_; }
  const std::vector<v1::PoseEstimate>& poses() const { return poses_; }

 private:
  Subscriber sub_;
  Producer producer_;
  bool live_ = false;
  std::vector<v1::PoseEstimate> poses_;
};

// Names in `dir`, without "." and "..".
std::vector<std::string> FilesIn(const std::string& dir);

// The checkpoint as the daemon would read it at start (nullopt: missing or
// unusable, *error says why).
std::optional<v1::MapFile> ReadCheckpoint(const DaemonProcess& d, std::string* error);

// Largest XY distance between an AP in `a` and the same AP in `b`; *common
// counts the APs in both.
double MaxXyDifference(const v1::ApMap& a, const v1::ApMap& b, int* common);

// Poses keyed by sensor time, for CompareXy.
std::map<int64_t, Eigen::Isometry3d> PosesByTime(const std::vector<v1::PoseEstimate>& poses);

}  // namespace viwid::daemon::testing
