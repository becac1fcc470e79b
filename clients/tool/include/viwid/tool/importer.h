// `viwid import`: plain files from a user's robot into one recording —
// odometry (TUM), bearings (CSV) and raw CSI (.npz, nexmon_csi pcap), merged
// in time order.
#pragma once

#include <string>
#include <vector>

#include "viwid/tool/nexmon_pcap.h"
#include "viwid/tool/npz_csi.h"
#include "viwid/v1/envelope.pb.h"
#include "viwid/v1/sensors.pb.h"

namespace viwid::tool {

struct ImportOptions {
  std::string odometry_tum;          // required
  std::string bearings_csv;          // optional
  // Every bearing of the CSV is front/back ambiguous (a linear array),
  // whatever its front_back_ambiguous column says.
  bool bearings_front_back_ambiguous = false;
  std::vector<std::string> csi_npz;  // optional, any number
  NpzCsiOptions csi;
  std::vector<std::string> nexmon_pcap;  // optional, any number
  NexmonPcapOptions nexmon;
  v1::OdometrySource odometry_source = v1::ODOMETRY_SOURCE_OTHER;
  std::string output;  // the recording to write
  std::string description;
  // Set by --rosbag: the bag that odometry_tum and the first rosbag_csi_files
  // of csi_npz (temporary files) came from; the header names the bag instead.
  std::string rosbag;
  size_t rosbag_csi_files = 0;
};

struct ImportReport {
  size_t odometry = 0, bearings = 0, csi = 0, records = 0;
  size_t ambiguous_bearings = 0;  // bearings marked front/back ambiguous
  std::vector<std::string> warnings;  // unsorted input, dropped duplicates, skipped packets, ...
};

// Reads every input, merges by sensor time (stable: odometry before bearings
// before CSI at equal times) and writes the recording. Throws InputError
// naming the file and line of the first malformed input.
ImportReport Import(const ImportOptions& options);

// The merge alone (what Import writes), for tests and other tools.
std::vector<v1::Envelope> MergeByTime(std::vector<v1::Envelope> envelopes);

}  // namespace viwid::tool
