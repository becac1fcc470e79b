// `viwid import --rosbag`: a ROS 1 bag into the plain files the importer
// reads. The reading is done by the Python client's module
// viwid.rosbag_import (compiled into the tool as a string) with Debian's
// python3-rosbag; this side runs it and collects what it wrote.
#pragma once

#include <string>
#include <vector>

namespace viwid::tool {

struct RosbagOptions {
  std::string bag;
  std::vector<std::string> csi_topics;  // empty: every rf_msgs/Wifi topic
  std::string odometry_topic;           // empty: the bag's only odometry topic
};

// What the reader wrote into the directory.
struct RosbagFiles {
  std::string odometry_tum;
  std::vector<std::string> csi_npz;  // one per transmitter, channel, bandwidth and CSI shape
};

// Prints the bag's topics with their types and message counts to stdout.
// Throws InputError when the bag cannot be read or python3-rosbag is missing.
void ListRosbagTopics(const std::string& bag);

// Converts the bag into `dir` (which must exist): odometry.tum and
// csi-N.npz. The reader prints its own summary and warnings; throws
// InputError when it fails (its reason is on stderr above).
RosbagFiles ConvertRosbag(const RosbagOptions& options, const std::string& dir);

}  // namespace viwid::tool
